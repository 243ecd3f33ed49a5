// mksat's path: bytes -> run_mksat (read, summed-area table, OpenEXR write) -> probe the table.
#include "fuzz_input.h"

#include <parvo/mksat.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "mksat-in");
    const std::string out = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid()) + "-mksat.exr";
    parvo::MakeSatOptions o;
    o.read = parvo_fuzz::small_read(o.read);
    o.sat.max_memory = o.read.max_memory * 4;
    o.sat.fix_nan = size % 2 ? parvo::FixNan::box3 : parvo::FixNan::none;
    try {
        (void)parvo::run_mksat(in, out, o);
        (void)parvo::probe_image(out);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in, out);
    }
    return 0;
}
