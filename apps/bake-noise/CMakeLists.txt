parvo_add_tool(bake-noise main.cpp)
