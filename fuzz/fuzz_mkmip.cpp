// mkmip's path: bytes -> run_mkmip (read, pyramid, tiled MIP OpenEXR write) -> read back.
#include "fuzz_input.h"

#include <parvo/mkmip.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "mkmip-in");
    const std::string out = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid()) + "-mkmip.exr";
    parvo::MakeTextureOptions o;
    o.read = parvo_fuzz::small_read(o.read);
    o.pyramid.fix_nan = size % 2 ? parvo::FixNan::black : parvo::FixNan::none;
    try {
        (void)parvo::run_mkmip(in, out, o);
        (void)parvo::probe_image(out);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in, out);
    }
    return 0;
}
