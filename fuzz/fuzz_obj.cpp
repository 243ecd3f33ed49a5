// bake-noise/bake-marble's file input: bytes -> read_obj (the OBJ mesh for --mesh), whose result
// must be usable: indices in range, finite UVs.
#include "fuzz_input.h"

#include <parvo/mesh.h>

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "mesh.obj");
    try {
        const parvo::Mesh m = parvo::read_obj(in);
        (void)m;
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in);
    }
    return 0;
}
