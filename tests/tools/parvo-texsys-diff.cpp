// parvo-texsys-diff — a test helper (never installed): reads two texture files' MIP levels
// through OIIO's TextureSystem (get_texels) and prints, per level both have,
//
//   level K WxH max_abs=X half_ulps=U
//
// where U is the largest difference in units of the half-float spacing at the larger value (so
// 1 means "the same to half rounding"). Exit 1 when the files cannot be read or differ in shape.
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

double half_spacing(double v) {  // the distance between neighbouring halfs around |v|
    const double a = std::abs(v);
    if (a < std::ldexp(1.0, -14)) return std::ldexp(1.0, -24);
    return std::ldexp(1.0, int(std::floor(std::log2(a))) - 10);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: parvo-texsys-diff A B\n");
        return 2;
    }
    using namespace OIIO;
    auto ts = std::shared_ptr<TextureSystem>(TextureSystem::create(false), [](TextureSystem* t) { TextureSystem::destroy(t); });
    ustring a(argv[1]), b(argv[2]);
    int levels_a = 0, levels_b = 0;
    ImageSpec sa, sb;
    if (!ts->get_texture_info(a, 0, ustring("miplevels"), TypeInt, &levels_a) ||
        !ts->get_texture_info(b, 0, ustring("miplevels"), TypeInt, &levels_b) || !ts->get_imagespec(a, 0, sa) ||
        !ts->get_imagespec(b, 0, sb) || sa.nchannels != sb.nchannels) {
        std::fprintf(stderr, "parvo-texsys-diff: cannot compare %s and %s: %s\n", argv[1], argv[2], ts->geterror().c_str());
        return 1;
    }
    TextureOpt opt;
    for (int k = 0; k < std::min(levels_a, levels_b); ++k) {
        const int w = std::max(1, sa.width >> k), h = std::max(1, sa.height >> k), nc = sa.nchannels;
        std::vector<float> pa(std::size_t(w) * h * nc), pb(pa.size());
        if (!ts->get_texels(a, opt, k, 0, w, 0, h, 0, 1, 0, nc, TypeFloat, pa.data()) ||
            !ts->get_texels(b, opt, k, 0, w, 0, h, 0, 1, 0, nc, TypeFloat, pb.data())) {
            std::fprintf(stderr, "parvo-texsys-diff: level %d: %s\n", k, ts->geterror().c_str());
            return 1;
        }
        double max_abs = 0, ulps = 0;
        for (std::size_t i = 0; i < pa.size(); ++i) {
            const double d = std::abs(double(pa[i]) - double(pb[i]));
            max_abs = std::max(max_abs, d);
            ulps = std::max(ulps, d / half_spacing(std::max(std::abs(pa[i]), std::abs(pb[i]))));
        }
        std::printf("level %d %dx%d max_abs=%.9g half_ulps=%.3f\n", k, w, h, max_abs, ulps);
    }
    return 0;
}
