parvo_add_tool(mkmip main.cpp)
