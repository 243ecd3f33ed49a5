// bake-noise/bake-marble --mesh: bytes -> read_obj, whose result must be usable (indices in
// range), then a small marble bake into the mesh's UV layout, as the tools do.
#include "fuzz_input.h"

#include <parvo/bake.h>
#include <parvo/mesh.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string in = parvo_fuzz::write_input(data, size, "mesh.obj");
    try {
        const parvo::Mesh m = parvo::read_obj(in);
        for (const parvo::Mesh::Triangle& t : m.triangles)
            for (int k = 0; k < 3; ++k)
                if (t.p[k] < 0 || std::size_t(t.p[k]) >= m.positions.size() || t.uv[k] < 0 ||
                    std::size_t(t.uv[k]) >= m.uvs.size())
                    parvo_fuzz::fail("read_obj returned an index out of range");
        parvo::Solid solid;
        solid.pattern = parvo::Pattern::marble;
        solid.octaves = 3;
        parvo::Surface s;
        s.kind = parvo::SurfaceKind::mesh;
        s.mesh = &m;
        parvo::BakeOptions o;
        o.width = o.height = 16;
        o.type = parvo::DataType::float32;
        o.reference_samples = 0;
        o.ramp = parvo::parse_ramp("marble");
        (void)parvo::bake_image(solid, s, o);
    } catch (const parvo::Error& e) {
        parvo_fuzz::check_error(e, in);
    }
    return 0;
}
