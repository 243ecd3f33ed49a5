// bake-marble — bake the lecture's marble (stripes perturbed by turbulence, through a colour ramp).
#include "bake_front.h"

int main(int argc, char** argv) { return parvo::bake_cli::main(parvo::bake_cli::Tool::marble, argc, argv); }
