parvo_add_tool(texbuild main.cpp)
