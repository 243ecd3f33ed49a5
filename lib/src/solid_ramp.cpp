// Colour ramps: stop parsing, presets and the three interpolations.
#include <parvo/ramp.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace parvo {

namespace {

struct Preset {
    const char* name;
    const char* stops;
};
constexpr Preset kPresets[] = {
    {"marble", "0:39404c,0.1:7f8796,0.25:c9c8c6,0.5:ece9e3,1:f8f6f2"},
    {"wood", "0:5a3217,0.3:8a5a2e,0.65:b98450,1:d6a66a"},
    {"grey", "0:000000,1:ffffff"},
    {"fire", "0:000000,0.3:6e0a00,0.55:e04800,0.8:ffc030,1:fffbe0"},
};

float hex_channel(const std::string& h, int i) { return float(std::strtol(h.substr(2 * i, 2).c_str(), nullptr, 16)) / 255.0f; }

}  // namespace

std::vector<std::string> ramp_presets() {
    std::vector<std::string> v;
    for (const auto& p : kPresets) v.emplace_back(p.name);
    return v;
}

ColorRamp parse_ramp(const std::string& text, RampInterp interp) {
    std::string spec = text;
    for (const auto& p : kPresets)
        if (text == p.name) spec = p.stops;
    ColorRamp r;
    r.interp = interp;
    std::size_t pos = 0;
    while (pos <= spec.size()) {
        const std::size_t end = std::min(spec.find(',', pos), spec.size());
        const std::string item = spec.substr(pos, end - pos);
        const std::size_t colon = item.find(':');
        auto bad = [&](const std::string& why) {
            std::string presets;
            for (const auto& n : ramp_presets()) presets += (presets.empty() ? "" : ", ") + n;
            throw UsageError(fmt::format("ramp '{}': stop '{}' {} (stops are T:RRGGBB separated by commas, "
                                         "or a preset: {})", text, item, why, presets));
        };
        if (colon == std::string::npos) bad("has no ':'");
        RampStop st;
        char* e = nullptr;
        const std::string t = item.substr(0, colon);
        st.t = std::strtod(t.c_str(), &e);
        if (t.empty() || *e || !(st.t >= 0 && st.t <= 1)) bad("has a position outside [0, 1]");
        std::string hex = item.substr(colon + 1);
        if (!hex.empty() && hex[0] == '#') hex.erase(0, 1);
        if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
            bad("needs a colour of six hex digits");
        for (int c = 0; c < 3; ++c) st.rgb[c] = hex_channel(hex, c);
        if (!r.stops.empty() && !(st.t > r.stops.back().t)) bad("is not after the previous stop");
        r.stops.push_back(st);
        pos = end + 1;
    }
    if (r.stops.size() < 2) throw UsageError(fmt::format("ramp '{}' needs at least two stops", text));
    return r;
}

void ColorRamp::eval(float v, float rgb[3]) const {
    const int n = int(stops.size());
    if (n == 0) {
        rgb[0] = rgb[1] = rgb[2] = v;
        return;
    }
    const double x = std::isnan(v) ? 0.0 : double(v);
    int i = 0;
    while (i + 2 < n && x >= stops[i + 1].t) ++i;
    const double t0 = stops[i].t, t1 = stops[std::min(i + 1, n - 1)].t;
    const double u = n == 1 ? 0.0 : std::clamp((x - t0) / (t1 - t0), 0.0, 1.0);
    for (int c = 0; c < 3; ++c) {
        // Control points i-1..i+2 with reflected phantoms at the ends.
        auto at = [&](int k) -> double {
            if (k < 0) return 2.0 * stops[0].rgb[c] - stops[std::min(1, n - 1)].rgb[c];
            if (k >= n) return 2.0 * stops[n - 1].rgb[c] - stops[std::max(n - 2, 0)].rgb[c];
            return stops[k].rgb[c];
        };
        const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
        const double u2 = u * u, u3 = u2 * u;
        double out = 0;
        switch (interp) {
            case RampInterp::linear: out = p1 + u * (p2 - p1); break;
            case RampInterp::catmull_rom:
                out = 0.5 * ((2.0 * p1) + (p2 - p0) * u + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2 +
                             (3.0 * p1 - p0 - 3.0 * p2 + p3) * u3);
                break;
            case RampInterp::bspline:
                out = ((1.0 - u) * (1.0 - u) * (1.0 - u) * p0 + (3.0 * u3 - 6.0 * u2 + 4.0) * p1 +
                       (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) * p2 + u3 * p3) / 6.0;
                break;
        }
        double lo = stops[0].rgb[c], hi = lo;
        for (const auto& s : stops) lo = std::min(lo, double(s.rgb[c])), hi = std::max(hi, double(s.rgb[c]));
        rgb[c] = float(std::clamp(out, lo, hi));
    }
}

void ColorRamp::apply(const float* v, std::size_t n, float* rgb) const {
    for (std::size_t q = 0; q < n; ++q) eval(v[q], rgb + 3 * q);
}

}  // namespace parvo
