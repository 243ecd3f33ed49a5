parvo_add_tool(mksat main.cpp)
