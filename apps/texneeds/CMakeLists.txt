parvo_add_tool(texneeds main.cpp)
