// parvo-texsys — a test helper (never installed): opens a texture with OIIO's TextureSystem, the
// client maketx's files are made for, and prints what it reads: the metadata it acts on and
// lookups on a grid at several filter widths, one line each, for tests/cli/maketx_compare.sh.
//
//   parvo-texsys FILE [N]     N x N lookups (default 9) at widths 0, 1/256, 1/64, 1/16, 1/4, 1
//
// Output: "info NAME VALUE" lines (textureformat, wrapmodes, fingerprint = oiio:SHA-1,
// constantcolor, averagecolor, channels, resolution; "-" where TextureSystem has none), then
// "tex S T WIDTH C0 C1 ..." (texture()) or, for a lat-long map, "env X Y Z WIDTH C0 ..."
// (environment() along the direction). Exit 1 when the file does not open.
#include <OpenImageIO/Imath.h>
#include <OpenImageIO/texture.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

std::string info_string(OIIO::TextureSystem* ts, OIIO::ustring f, const char* name) {
    OIIO::ustring s;
    return ts->get_texture_info(f, 0, OIIO::ustring(name), OIIO::TypeString, &s) ? s.string() : "-";
}

std::string info_floats(OIIO::TextureSystem* ts, OIIO::ustring f, const char* name, int n) {
    std::vector<float> v(std::size_t(std::max(n, 1)));
    if (!ts->get_texture_info(f, 0, OIIO::ustring(name), OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, n), v.data()))
        return "-";
    std::string s;
    for (float x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return std::fprintf(stderr, "usage: parvo-texsys FILE [N]\n"), 2;
    const OIIO::ustring file(argv[1]);
    const int n = argc > 2 ? std::atoi(argv[2]) : 9;
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    ts->attribute("autotile", 0);
    int channels = 0, res[2] = {0, 0};
    if (!ts->get_texture_info(file, 0, OIIO::ustring("channels"), OIIO::TypeInt, &channels))
        return std::fprintf(stderr, "parvo-texsys: %s: %s\n", argv[1], ts->geterror().c_str()), 1;
    ts->get_texture_info(file, 0, OIIO::ustring("resolution"), OIIO::TypeDesc(OIIO::TypeDesc::INT, 2), res);
    const std::string format = info_string(ts, file, "textureformat");
    std::printf("info textureformat %s\n", format.c_str());
    std::printf("info wrapmodes %s\n", info_string(ts, file, "wrapmodes").c_str());
    std::printf("info fingerprint %s\n", info_string(ts, file, "oiio:SHA-1").c_str());
    std::printf("info constantcolor %s\n", info_floats(ts, file, "constantcolor", channels).c_str());
    std::printf("info averagecolor %s\n", info_floats(ts, file, "averagecolor", channels).c_str());
    std::printf("info channels %d\ninfo resolution %dx%d\n", channels, res[0], res[1]);
    const bool env = format == "LatLong Environment";
    std::vector<float> out(static_cast<std::size_t>(channels));
    for (float w : {0.0f, 1 / 256.0f, 1 / 64.0f, 1 / 16.0f, 0.25f, 1.0f})
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                OIIO::TextureOpt opt;  // the files' own wrap modes, TextureSystem's default filtering
                const float s = (i + 0.37f) / n, t = (j + 0.61f) / n;
                bool okay;
                if (env) {
                    // The direction of (s, t) on OIIO's lat-long map (y up, s = 0 at -z... as TextureSystem maps it).
                    const float phi = 2 * float(M_PI) * s, theta = float(M_PI) * t;
                    const Imath::V3f R(std::sin(theta) * std::sin(phi), std::cos(theta),
                                             -std::sin(theta) * std::cos(phi));
                    const Imath::V3f d(w, 0, 0), e(0, 0, w);
                    okay = ts->environment(file, opt, R, d, e, channels, out.data());
                    std::printf("env %.4f %.4f %.4f %g", R.x, R.y, R.z, w);
                } else {
                    okay = ts->texture(file, opt, s, t, w, 0, 0, w, channels, out.data());
                    std::printf("tex %.4f %.4f %g", s, t, w);
                }
                if (!okay) return std::fprintf(stderr, "\nparvo-texsys: %s\n", ts->geterror().c_str()), 1;
                for (float v : out) std::printf(" %.7g", v);
                std::printf("\n");
            }
    OIIO::TextureSystem::destroy(ts);
    return 0;
}
