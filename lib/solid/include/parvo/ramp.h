// parvo/ramp.h — colour ramps: a pattern value in [0, 1] to an RGB colour. (layer: solid)
//
//   parvo::ColorRamp r = parvo::parse_ramp("0:f4f1ec,0.6:b9b6b0,0.85:6b6f78,1:2b2d33");
//   r.interp = parvo::RampInterp::catmull_rom;
//   float rgb[3];  r.eval(0.7f, rgb);
//
// Stops are (position, colour); colours are display values (sRGB-encoded, as colour pickers
// give them) and are interpolated as such, like gradient editors do. Between stops i and i+1
// the ramp runs over the fractional stop index u = i + (v - t_i)/(t_{i+1} - t_i):
//   linear       straight lines between stops
//   catmull-rom  passes through every stop, C1 in u (a kink at unevenly spaced stops)
//   bspline      uniform cubic B-spline on the stops as control points: smoother, passes only
//                through the first and last stop
// Ends use reflected phantom stops. Results are clamped to the stops' range per channel, so
// spline overshoot never leaves the palette. Values outside [0, 1] clamp to the end stops.
//
// Presets: "marble" (the lecture's white marble with grey-blue veins), "wood", "grey", "fire".
#pragma once
#include <parvo/enums.h>

#include <string>
#include <vector>

namespace parvo {

enum class RampInterp { linear, catmull_rom, bspline };
template <> struct EnumNames<RampInterp> {
    static constexpr std::string_view what = "ramp interpolation";
    static constexpr std::pair<RampInterp, std::string_view> names[] = {
        {RampInterp::linear, "linear"}, {RampInterp::catmull_rom, "catmull-rom"}, {RampInterp::bspline, "bspline"}};
};

struct RampStop {
    double t = 0;
    float rgb[3] = {0, 0, 0};
};

struct ColorRamp {
    std::vector<RampStop> stops;  // positions strictly increasing
    RampInterp interp = RampInterp::linear;

    void eval(float v, float rgb[3]) const;
    // n values to n interleaved RGB triples.
    void apply(const float* v, std::size_t n, float* rgb) const;
};

// "marble", "wood", "grey", "fire", or stops "T:RRGGBB,T:RRGGBB,..." (two or more, '#' optional).
// Throws UsageError naming the problem.
ColorRamp parse_ramp(const std::string& text, RampInterp interp = RampInterp::linear);
std::vector<std::string> ramp_presets();

}  // namespace parvo
