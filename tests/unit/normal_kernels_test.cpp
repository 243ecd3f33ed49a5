// The fused 3×3 normal rows (normal_kernels.cpp) against the generic loops they replace: the
// gradient from height_gradient and normal.cpp's formula give the same bits. ctest runs this
// again with PARVO_NO_AVX512 and PARVO_NO_SIMD, so every kernel path is held to it.
#include <parvo/normal.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace parvo;

TEST_CASE("fused 3x3 normal rows give the generic loop's bits", "[normal][normal_kernels]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    for (auto [w, h] : {std::pair{37, 23}, std::pair{1, 5}, std::pair{2, 1}, std::pair{64, 3}}) {
        std::vector<float> hf(std::size_t(w) * h);
        for (float& v : hf) v = u(rng);
        for (DerivKernel kern : {DerivKernel::central, DerivKernel::sobel, DerivKernel::prewitt, DerivKernel::scharr})
            for (WrapMode m : {WrapMode::black, WrapMode::clamp, WrapMode::periodic, WrapMode::mirror})
                for (NormalEncoding e : {NormalEncoding::float32, NormalEncoding::unorm, NormalEncoding::xy})
                    for (NormalConvention c : {NormalConvention::gl, NormalConvention::dx}) {
                        NormalOptions o;
                        o.kernel = kern, o.encoding = e, o.convention = c, o.scale = 3.5, o.type = DataType::float32;
                        const Wrap wrap{m, m == WrapMode::black ? WrapMode::mirror : m};
                        const int nc = e == NormalEncoding::xy ? 2 : 3;
                        Image out(w, h, nc, DataType::float32);
                        height_to_normal(hf.data(), w, h, o, wrap, out);
                        std::vector<float> gx(hf.size()), gy(hf.size());
                        height_gradient(hf.data(), w, h, derivative_taps(kern, 1), wrap, gx.data(), gy.data());
                        const float st = float(strength(o, w)), vsign = c == NormalConvention::gl ? 1.f : -1.f;
                        const bool unsig = e != NormalEncoding::float32;
                        const float off = unsig ? 0.5f : 0.f, mul = unsig ? 0.5f : 1.f;
                        int differ = 0;
                        for (int y = 0; y < h; ++y)
                            for (int x = 0; x < w; ++x) {
                                const std::size_t i = std::size_t(y) * w + x;
                                const float nx = -st * gx[i], ny = vsign * st * gy[i];
                                const float inv = mul / std::sqrt(nx * nx + ny * ny + 1.f);
                                const float want[3] = {nx * inv + off, ny * inv + off, inv + off};
                                differ += std::memcmp(want, out.row<float>(y) + std::size_t(x) * nc, sizeof(float) * nc) != 0;
                            }
                        INFO(w << "x" << h << " " << to_string(kern) << " " << to_string(m) << " " << to_string(e));
                        CHECK(differ == 0);
                    }
    }
}
