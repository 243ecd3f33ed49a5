// bake-noise — bake noise, turbulence, fBm, marble or wood to an image, a UV layout or a volume.
#include "bake_front.h"

int main(int argc, char** argv) { return parvo::bake_cli::main(parvo::bake_cli::Tool::noise, argc, argv); }
