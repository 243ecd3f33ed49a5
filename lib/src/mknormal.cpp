// mknormal's job: read → height_to_normal → write, with times, throughput and the float error.
#include <parvo/mknormal.h>

#include <algorithm>
#include <cmath>

namespace parvo {

Json normal_angle_error(const Image& encoded, const Image& height, const NormalOptions& o, Wrap wrap) {
    const int w = height.width(), h = height.height();
    const DerivativeTaps k = derivative_taps(o.kernel, o.sigma);
    const std::vector<float> hp = height_plane(height, o.channel);
    const std::vector<float> got = decode_normals(encoded, o.encoding);
    const double st = strength(o, w), vsign = o.convention == NormalConvention::gl ? 1 : -1;
    const int r = k.radius, n = 2 * r + 1;
    auto at = [&](int x, int y) -> double {
        const int xx = wrap_index(x, w, wrap.s), yy = wrap_index(y, h, wrap.t);
        return xx < 0 || yy < 0 ? 0.0 : double(hp[std::size_t(yy) * w + xx]);
    };
    double worst = 0, sum = 0;
    std::vector<double> vs(w), vd(w);
    for (int y = 0; y < h; ++y) {
        // Separable evaluation in double, edges by wrap_index on every tap (no padding tricks).
        std::fill(vs.begin(), vs.end(), 0.0);
        std::fill(vd.begin(), vd.end(), 0.0);
        for (int x = 0; x < w; ++x)
            for (int j = 0; j < n; ++j) {
                const double v = at(x, y + j - r);
                vs[x] += k.s[j] * v;
                vd[x] += k.d[j] * v;
            }
        for (int x = 0; x < w; ++x) {
            double gx = 0, gy = 0;
            for (int i = 0; i < n; ++i) {
                const int xx = wrap_index(x + i - r, w, wrap.s);
                if (xx < 0) continue;
                gx += k.d[i] * vs[xx];
                gy += k.s[i] * vd[xx];
            }
            const double nx = -st * gx, ny = vsign * st * gy, len = std::sqrt(nx * nx + ny * ny + 1);
            const float* g = got.data() + (std::size_t(y) * w + x) * 3;
            // atan2(|a×b|, a·b): acos of a dot product near 1 would floor at ~0.01° in float.
            const double ax = nx / len, ay = ny / len, az = 1 / len;
            const double cx = ay * g[2] - az * g[1], cy = az * g[0] - ax * g[2], cz = ax * g[1] - ay * g[0];
            const double a = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * g[0] + ay * g[1] + az * g[2]) * 180 / M_PI;
            worst = std::max(worst, a);
            sum += a * a;
        }
    }
    return {{"max_deg", worst}, {"rms_deg", std::sqrt(sum / (double(w) * h))}};
}

MakeNormalResult make_normal(const std::string& input, const std::string& output, const MakeNormalOptions& o) {
    refuse_overwriting_input({input}, output);
    MakeNormalResult res;
    Json& rep = res.report;
    Stopwatch total, sw;
    ReadOptions ro = o.read;
    ro.colorspace = ColorSpace::raw;
    Image src = read_image(input, ro);
    const double read_s = sw.seconds();
    rep["input"] = {{"path", input},
                    {"width", src.width()},
                    {"height", src.height()},
                    {"channels", src.channels()},
                    {"type", to_string(src.spec().original_type)}};
    sw.reset();
    NormalResult nr;
    try {
        nr = height_to_normal(src, o.normal);
    } catch (const Error& e) {
        throw Error(input, e.what());
    }
    const double conv_s = sw.seconds();
    res.warnings = nr.warnings;
    const NormalOptions& no = o.normal;
    rep["settings"] = {{"kernel", to_string(no.kernel)},         {"sigma", no.sigma},
                       {"strength", nr.strength},                {"wrap", to_string(nr.wrap)},
                       {"convention", to_string(no.convention)}, {"encoding", to_string(no.encoding)},
                       {"channel", to_string(no.channel)},       {"output", to_string(no.output)},
                       {"type", to_string(nr.image.storage())}};
    sw.reset();
    write_image(output, nr.image, o.write);
    const double write_s = sw.seconds();
    const double mpix = double(src.width()) * src.height() / 1e6;
    rep["output"] = output;
    rep["seconds"] = {{"read", read_s}, {"convert", conv_s}, {"write", write_s}, {"total", total.seconds()}};
    rep["throughput_mpixel_s"] = conv_s > 0 ? mpix / conv_s : 0.0;
    rep["quantization_tilt_deg"] = quantization_tilt_degrees(no, src.width(), src.spec().original_type);
    rep["warnings"] = res.warnings;
    if (o.measure && no.output == NormalOutput::normal)
        rep["error_vs_double"] = normal_angle_error(nr.image, src, no, nr.wrap);
    rep["peak_mib"] = peak_memory_mib();
    return res;
}

}  // namespace parvo
