#include <parvo/filter.h>

#include <catch2/catch.hpp>

#include <cmath>

using namespace parvo;

TEST_CASE("resampling weights sum to 1 at every phase", "[filter]") {
    const int sizes[][2] = {{2, 1}, {3, 1}, {5, 2}, {7, 3}, {15, 7}, {17, 8}, {17, 9}, {1000, 3}, {8, 4}, {9, 9}};
    for (const Filter f : {Filter::box, Filter::triangle, Filter::lanczos3, Filter::kaiser, Filter::mitchell,
                           Filter::bspline, Filter::gaussian})
        for (const WrapMode wm : {WrapMode::clamp, WrapMode::periodic, WrapMode::mirror, WrapMode::black})
            for (const auto& s : sizes) {
                const Weights w = resample_weights(s[0], s[1], kernel(f), wm);
                for (int i = 0; i < s[1]; ++i) {
                    double sum = 0;
                    for (int t = 0; t < w.taps; ++t) sum += w.weight_d[std::size_t(i) * w.taps + t];
                    INFO(to_string(f) << " " << s[0] << "->" << s[1] << " phase " << i);
                    REQUIRE(sum == Approx(1.0).margin(1e-12));
                }
            }
}

TEST_CASE("box weights are the exact area of each input texel", "[filter]") {
    // 5 -> 2: output 0 covers [0, 2.5): texels 0, 1 whole and half of texel 2.
    const Weights w = resample_weights(5, 2, kernel(Filter::box), WrapMode::clamp);
    REQUIRE(w.taps == 3);
    CHECK(w.index[0] == 0);
    CHECK(w.weight_d[0] == Approx(0.4));
    CHECK(w.weight_d[1] == Approx(0.4));
    CHECK(w.index[2] == 2);
    CHECK(w.weight_d[2] == Approx(0.2));
}

TEST_CASE("every input texel contributes with its true total weight", "[filter]") {
    for (const auto& s : {std::pair{5, 2}, std::pair{17, 8}, std::pair{513, 256}, std::pair{7, 1}}) {
        const Weights w = resample_weights(s.first, s.second, kernel(Filter::box), WrapMode::clamp);
        std::vector<double> total(s.first, 0.0);
        for (int i = 0; i < s.second; ++i)
            for (int t = 0; t < w.taps; ++t)
                if (w.index[std::size_t(i) * w.taps + t] >= 0)
                    total[w.index[std::size_t(i) * w.taps + t]] += w.weight_d[std::size_t(i) * w.taps + t];
        for (double t : total) REQUIRE(t == Approx(double(s.second) / s.first));
    }
}

TEST_CASE("wrap modes map indices as OIIO names them", "[filter]") {
    CHECK(wrap_index(-1, 5, WrapMode::black) == -1);
    CHECK(wrap_index(-1, 5, WrapMode::clamp) == 0);
    CHECK(wrap_index(-1, 5, WrapMode::periodic) == 4);
    CHECK(wrap_index(-1, 5, WrapMode::mirror) == 0);
    CHECK(wrap_index(6, 5, WrapMode::mirror) == 3);
    CHECK(wrap_index(12, 5, WrapMode::periodic) == 2);
    CHECK(wrap_index(0, 1, WrapMode::mirror) == 0);
    CHECK(wrap_index(-7, 1, WrapMode::mirror) == 0);
    Wrap w = parse_wrap("periodic,clamp");
    CHECK(w.s == WrapMode::periodic);
    CHECK(w.t == WrapMode::clamp);
    CHECK(to_string(parse_wrap("mirror")) == "mirror,mirror");
    CHECK_THROWS_AS(parse_wrap("repeat"), UsageError);
}

TEST_CASE("kernels vanish outside their support and are 1 at the centre", "[filter]") {
    for (const Filter f : {Filter::box, Filter::triangle, Filter::lanczos3, Filter::kaiser, Filter::gaussian}) {
        const Kernel k = kernel(f);
        CHECK(k(0.0) == Approx(1.0));
        CHECK(k(k.radius) == 0.0);
        CHECK(k(-k.radius - 0.1) == 0.0);
    }
    CHECK(kernel(Filter::lanczos3)(1.0) == Approx(0.0).margin(1e-15));  // zero crossings at integers
    CHECK(kernel(Filter::mitchell)(0.0) == Approx(8.0 / 9.0));
}
