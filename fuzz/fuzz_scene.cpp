// texrender --scene's path: bytes -> load_scene_file (strict JSON, meshes, transforms, bakes) ->
// textures -> render. The input sits in DIR/scenes/ beside ../bricks.png and ../quad.obj, so
// the seed scenes (data/scenes) resolve their files. Sizes are capped to keep runs short.
#include "fuzz_input.h"

#include <parvo/scene_file.h>

#include <algorithm>
#include <filesystem>

namespace {

std::string make_dir() {
    const std::string dir = "/dev/shm/parvo-fuzz-" + std::to_string(::getpid()) + "-scene";
    std::filesystem::create_directories(dir + "/scenes");
    parvo::Image bricks(16, 16, 3, parvo::DataType::uint8);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) bricks.set(x, y, c, float((x / 4 + y / 2 + c) % 3) / 2.f);
    parvo::write_image(dir + "/bricks.png", bricks);
    const char quad[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    parvo_fuzz::write_input(reinterpret_cast<const uint8_t*>(quad), sizeof quad - 1, "scene/quad.obj");
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string dir = make_dir();
    (void)dir;
    const std::string in = parvo_fuzz::write_input(data, size, "scene/scenes/in.json");
    parvo::SceneFile f;
    try {
        f = parvo::load_scene_file(in);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in);
        return 0;
    }
    f.width = std::min(f.width, 24), f.height = std::min(f.height, 18);
    parvo::TextureOptions base;
    base.read = parvo_fuzz::small_read(base.read);
    for (parvo::TextureSource& t : f.textures)
        if (t.bake) t.bake->resolution = std::min(t.bake->resolution, 32);
    try {
        (void)parvo::render_scene_file(f, parvo::load_scene_textures(f, base));
    } catch (const parvo::Error& e) {
        // A refusal names the scene file, or the texture file it read.
        const auto named = std::find_if(f.textures.begin(), f.textures.end(), [&](const parvo::TextureSource& t) {
            return !t.file.empty() && std::string(e.what()).rfind(t.file + ": ", 0) == 0;
        });
        parvo_fuzz::check_error(e, in, named == f.textures.end() ? "" : named->file);
    }
    return 0;
}
