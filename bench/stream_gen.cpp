// The stream bench's large inputs, made by a streaming writer (RowWriter) in bands: no image is
// held. `stream_gen W H CHANNELS TYPE OUT` writes a deterministic texture: waves of a few
// hundred texels with a little hashed noise (so zip finds some, not all, redundancy), and for
// 4 channels a varying alpha, the colour premultiplied by it. Needs nothing beyond the library.
#include <parvo/enums.h>
#include <parvo/stream.h>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <vector>

namespace {

float hashed(uint32_t x, uint32_t y, uint32_t c) {  // [0, 1)
    uint32_t h = x * 0x9e3779b1u ^ (y + 0x7f4a7c15u) * 0x85ebca6bu ^ c * 0xc2b2ae35u;
    h ^= h >> 15, h *= 0x2c1b3c6du, h ^= h >> 12;
    return float(h >> 8) * (1.f / 16777216.f);
}

// Waves sin(kx + phase(y)) = sin(kx)cos(phase) + cos(kx)sin(phase): a column table and two
// values a row, so a 32768² RGBA file takes seconds to make, not minutes.
struct Waves {
    std::vector<float> s, c;  // per column and wave (4: three colours, alpha)
    explicit Waves(int w) : s(std::size_t(w) * 4), c(std::size_t(w) * 4) {
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 4; ++k) {
                const double f = k < 3 ? 0.0023 * (k + 1) : 0.0017;
                s[std::size_t(x) * 4 + k] = float(std::sin(f * x)), c[std::size_t(x) * 4 + k] = float(std::cos(f * x));
            }
    }
    void row(int y, int w, int nc, float* out) const {
        float ps[4], pc[4];
        for (int k = 0; k < 4; ++k) {
            const double p = k < 3 ? 1.7 * std::sin(0.0013 * y + k) : 0.9 * std::sin(0.0011 * y);
            ps[k] = float(std::sin(p)), pc[k] = float(std::cos(p));
        }
        for (int x = 0; x < w; ++x) {
            const float* sx = &s[std::size_t(x) * 4];
            const float* cx = &c[std::size_t(x) * 4];
            const float a = nc == 4 ? 0.75f + 0.2f * (sx[3] * pc[3] + cx[3] * ps[3]) : 1.f;
            float* o = out + std::size_t(x) * nc;
            for (int k = 0; k < nc && k < 3; ++k)
                o[k] = a * (0.5f + 0.35f * (sx[k] * pc[k] + cx[k] * ps[k]) +
                            0.03f * (hashed(uint32_t(x), uint32_t(y), uint32_t(k)) - 0.5f));
            if (nc == 4) o[3] = a;
        }
    }
};

}  // namespace

int main(int argc, char** argv) try {
    if (argc != 6) {
        fmt::print(stderr, "usage: stream_gen W H CHANNELS TYPE OUT\n");
        return 2;
    }
    const int w = std::atoi(argv[1]), h = std::atoi(argv[2]), nc = std::atoi(argv[3]);
    const auto type = parvo::parse_enum<parvo::DataType>(argv[4]);
    if (w < 1 || h < 1 || nc < 1 || nc > 4) {
        fmt::print(stderr, "stream_gen: error: bad size or channel count (1-4)\n");
        return 2;
    }
    parvo::ImageSpec spec;
    spec.width = w, spec.height = h, spec.channels = nc, spec.channel_names = parvo::default_channel_names(nc);
    if (nc == 4) spec.alpha_channel = 3, spec.alpha_premultiplied = true;
    spec.original_type = type;
    auto out = parvo::RowWriter::create(argv[5], spec, type);
    const int band = std::max(1, int((std::size_t(8) << 20) / (std::size_t(w) * nc * 4)));
    parvo::ImageSpec bs = spec;
    const Waves waves(w);
    for (int y0 = 0; y0 < h; y0 += band) {
        bs.height = std::min(band, h - y0);
        parvo::Image rows(bs, type, parvo::Uninitialized{});
        tbb::parallel_for(0, bs.height, [&](int i) {
            std::vector<float> f(std::size_t(w) * nc);
            waves.row(y0 + i, w, nc, f.data());
            rows.set_row(i, f.data());
        });
        out->write(bs.height, rows.raw());
    }
    out->close();
    fmt::print("{}: {}x{} {} channels {}, streamed {}\n", argv[5], w, h, nc, argv[4], out->streamed());
    return 0;
} catch (const std::exception& e) {
    fmt::print(stderr, "stream_gen: error: {}\n", e.what());
    return 1;
}
