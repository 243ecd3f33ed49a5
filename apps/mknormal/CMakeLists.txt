parvo_add_tool(mknormal main.cpp)
