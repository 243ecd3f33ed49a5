// texrender's path: bytes -> Texture::load (a pyramid file or a plain image) -> render a small
// tilted plane with every level in use.
#include "fuzz_input.h"

#include <parvo/render.h>
#include <parvo/sample.h>
#include <parvo/scene.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "texrender-in");
    parvo::TextureOptions t;
    t.read = parvo_fuzz::small_read(t.read);
    t.rip = size % 2;
    try {
        const parvo::Texture tex = parvo::Texture::load(in, t);
        parvo::SceneOptions so;
        so.angle = 75;
        const parvo::Scene scene = parvo::make_scene(so);
        const parvo::Maps maps{&tex, nullptr, nullptr};
        parvo::SampleOptions sample;
        sample.method = t.rip ? parvo::Method::ripmap : parvo::Method::trilinear;
        (void)parvo::render(scene, 16, 12, maps, sample);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in);
    }
    return 0;
}
