// mknormal's path: bytes -> run_mknormal (read heights, derivative kernel, encode, write).
#include "fuzz_input.h"

#include <parvo/mknormal.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "mknormal-in");
    const std::string out = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid()) + "-mknormal.png";
    parvo::MakeNormalOptions o;
    o.read = parvo_fuzz::small_read(o.read);
    try {
        (void)parvo::run_mknormal(in, out, o);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in, out);
    }
    return 0;
}
