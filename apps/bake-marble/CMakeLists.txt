# The same front as bake-noise (cli/bake_options.h), with the pattern fixed to marble and a marble ramp by default.
parvo_add_tool(bake-marble main.cpp)
