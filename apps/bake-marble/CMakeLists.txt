# Same front as bake-noise, with the pattern fixed to marble and a marble ramp by default.
parvo_add_tool(bake-marble main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../bake-noise/bake_front.cpp)
target_include_directories(bake-marble PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../bake-noise)
