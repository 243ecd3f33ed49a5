#include <parvo/filter.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace parvo {

Wrap parse_wrap(const std::string& text) {
    const auto comma = text.find(',');
    Wrap w;
    w.s = parse_enum<WrapMode>(text.substr(0, comma));
    w.t = comma == std::string::npos ? w.s : parse_enum<WrapMode>(text.substr(comma + 1));
    return w;
}

std::string to_string(const Wrap& w) {
    return std::string(to_string(w.s)) + "," + std::string(to_string(w.t));
}

int wrap_index(int i, int n, WrapMode m) {
    if (i >= 0 && i < n) return i;
    switch (m) {
        case WrapMode::black: return -1;
        case WrapMode::clamp: return i < 0 ? 0 : n - 1;
        case WrapMode::periodic: return ((i % n) + n) % n;
        case WrapMode::mirror: {
            const int period = 2 * n;
            int k = ((i % period) + period) % period;
            return k < n ? k : period - 1 - k;
        }
    }
    return -1;
}

namespace {

double sinc(double x) {
    if (std::abs(x) < 1e-8) return 1.0;
    const double px = std::numbers::pi * x;
    return std::sin(px) / px;
}

// Modified Bessel function of the first kind, order 0 (series; converges fast for x <= 20).
double bessel_i0(double x) {
    double sum = 1.0, term = 1.0;
    for (int k = 1; k < 50; ++k) {
        term *= (x / (2.0 * k)) * (x / (2.0 * k));
        sum += term;
        if (term < 1e-17 * sum) break;
    }
    return sum;
}

// Mitchell-Netravali cubic with B = C = 1/3.
double mitchell(double x) {
    constexpr double B = 1.0 / 3.0, C = 1.0 / 3.0;
    x = std::abs(x);
    if (x < 1)
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) / 6;
    if (x < 2)
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x + (8 * B + 24 * C)) / 6;
    return 0;
}

double cubic_bspline(double x) {
    x = std::abs(x);
    if (x < 1) return (4 - 6 * x * x + 3 * x * x * x) / 6;
    if (x < 2) return (2 - x) * (2 - x) * (2 - x) / 6;
    return 0;
}

}  // namespace

double Kernel::operator()(double x) const {
    const double ax = std::abs(x);
    if (ax >= radius) return 0.0;
    switch (filter) {
        case Filter::box: return 1.0;
        case Filter::triangle: return 1.0 - ax;
        case Filter::lanczos3: return sinc(x) * sinc(x / 3.0);
        case Filter::kaiser: {  // NVTT's default: width 3, alpha 4, stretch 1
            const double t = ax / radius;
            return sinc(x) * bessel_i0(4.0 * std::sqrt(1.0 - t * t)) / bessel_i0(4.0);
        }
        case Filter::mitchell: return mitchell(x);
        case Filter::bspline: return cubic_bspline(x);
        case Filter::gaussian: return std::exp(-2.0 * x * x);  // sigma = 0.5 output texels
    }
    return 0.0;
}

Kernel kernel(Filter f) {
    switch (f) {
        case Filter::box: return {f, 0.5};
        case Filter::triangle: return {f, 1.0};
        case Filter::lanczos3: case Filter::kaiser: return {f, 3.0};
        case Filter::mitchell: case Filter::bspline: case Filter::gaussian: return {f, 2.0};
    }
    return {Filter::box, 0.5};
}

namespace {

// Weight of input texel [j0, j1) (in kernel units, centre at 0). The box is integrated
// exactly, so it is the true area average on any size ratio. Other kernels are sampled at the
// texel centre: integrating them over the texel would add a one-texel box blur at every step,
// which a cascade compounds into a whole texel of blur per level.
double texel_weight(const Kernel& k, double j0, double j1) {
    if (k.filter == Filter::box) {
        const double a = std::max(j0, -k.radius), b = std::min(j1, k.radius);
        return b > a ? b - a : 0.0;
    }
    return k(0.5 * (j0 + j1)) * (j1 - j0);
}

}  // namespace

// Output texel i covers input [i·s, (i+1)·s) with s = n/m; the kernel is stretched by s when
// minifying, and input texel j gets the kernel's weight over [j, j+1) (texel_weight).
Weights resample_weights(int n, int m, const Kernel& k, WrapMode wrap) {
    if (n == m) {  // same size: identity, whatever the kernel
        Weights w;
        w.taps = 1;
        for (int i = 0; i < n; ++i) w.index.push_back(i);
        w.weight.assign(std::size_t(n), 1.f);
        w.weight_d.assign(std::size_t(n), 1.0);
        return w;
    }
    const double s = double(n) / m, stretch = std::max(s, 1.0);
    const double support = k.radius * stretch;
    std::vector<std::vector<std::pair<int, double>>> rows(m);
    int taps = 1;
    for (int i = 0; i < m; ++i) {
        const double c = (i + 0.5) * s;
        const int j0 = int(std::floor(c - support)), j1 = int(std::ceil(c + support));
        double sum = 0;
        for (int j = j0; j < j1; ++j) {
            const double w = texel_weight(k, (j - c) / stretch, (j + 1 - c) / stretch);
            if (w == 0.0) continue;
            rows[i].emplace_back(wrap_index(j, n, wrap), w);
            sum += w;
        }
        if (rows[i].empty() || sum == 0.0) rows[i] = {{wrap_index(int(c), n, wrap), sum = 1.0}};
        for (auto& e : rows[i]) e.second /= sum;
        // Merge repeated indices (clamp/mirror/periodic fold taps onto the same texel).
        std::sort(rows[i].begin(), rows[i].end());
        std::vector<std::pair<int, double>> merged;
        for (const auto& e : rows[i]) {
            if (!merged.empty() && merged.back().first == e.first) merged.back().second += e.second;
            else merged.push_back(e);
        }
        rows[i] = std::move(merged);
        taps = std::max(taps, int(rows[i].size()));
    }
    Weights w;
    w.taps = taps;
    w.index.assign(std::size_t(m) * taps, -1);
    w.weight.assign(std::size_t(m) * taps, 0.f);
    w.weight_d.assign(std::size_t(m) * taps, 0.0);
    for (int i = 0; i < m; ++i)
        for (std::size_t t = 0; t < rows[i].size(); ++t) {
            w.index[std::size_t(i) * taps + t] = rows[i][t].first;
            w.weight_d[std::size_t(i) * taps + t] = rows[i][t].second;
            w.weight[std::size_t(i) * taps + t] = float(rows[i][t].second);
        }
    return w;
}

}  // namespace parvo
