parvo_add_tool(parvo-maketx main.cpp maketx_table.cpp)
