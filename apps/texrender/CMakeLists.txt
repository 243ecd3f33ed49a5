parvo_add_tool(texrender main.cpp options.cpp)
