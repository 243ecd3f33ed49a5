// Colour ramps (ramp.h): presets, stops and the three interpolations. ctest runs this again
// with PARVO_NO_AVX512 and PARVO_NO_SIMD (the ramp kernels).
#include <parvo/error.h>
#include <parvo/ramp.h>

#include <catch2/catch.hpp>

#include <cmath>

using namespace parvo;

TEST_CASE("colour ramps: presets, stops, three interpolations", "[ramp]") {
    ColorRamp r = parse_ramp("0:000000,0.5:#ff0000,1:ffffff");
    float c[3];
    r.eval(0.25f, c);
    CHECK(c[0] == Approx(0.5f));
    CHECK(c[1] == Approx(0.0f));
    r.eval(-1.0f, c);
    CHECK(c[0] == 0.0f);
    r.eval(2.0f, c);
    CHECK(c[2] == 1.0f);
    for (RampInterp in : {RampInterp::linear, RampInterp::catmull_rom, RampInterp::bspline}) {
        r.interp = in;
        r.eval(0.0f, c);
        CHECK(c[0] == Approx(0.0f).margin(1e-6));  // ends are always hit
        r.eval(1.0f, c);
        CHECK(c[1] == Approx(1.0f).margin(1e-6));
        r.eval(0.5f, c);
        if (in != RampInterp::bspline) CHECK(c[0] == Approx(1.0f));   // interpolating
        else CHECK(c[0] < 1.0f);                                     // approximating
        float prev = -1;
        for (float v = 0; v <= 1; v += 0.001f) {  // continuous, within the stops' range
            r.eval(v, c);
            CHECK(c[1] >= 0.0f);
            CHECK(c[1] <= 1.0f);
            if (prev >= 0) CHECK(std::fabs(c[1] - prev) < 0.02f);
            prev = c[1];
        }
    }
    for (const auto& name : ramp_presets()) CHECK(parse_ramp(name).stops.size() >= 2);
    CHECK_THROWS_AS(parse_ramp("0:fff"), UsageError);
    CHECK_THROWS_AS(parse_ramp("0:ffffff"), UsageError);
    CHECK_THROWS_AS(parse_ramp("0.5:ffffff,0.2:000000"), UsageError);
    CHECK_THROWS_AS(parse_ramp("nonsense"), UsageError);
    CHECK_THROWS_AS(parse_ramp("0:ffffff,1.5:000000"), UsageError);
}
