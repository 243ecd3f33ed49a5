// mknormal's job: read → height_to_normal → write, with times, throughput and the float error.
#include <parvo/mknormal.h>

#include <parvo/build_key.h>
#include <parvo/sat.h>  // repair_nonfinite
#include <parvo/report.h>
#include <parvo/stream.h>

#include "mknormal_stream.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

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

namespace {

double angle_deg(double ax, double ay, double az, double bx, double by, double bz) {
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;  // atan2: exact near 0
    return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * 180 / M_PI;
}

// h(x, y) and its exact gradient (∂h/∂x right, ∂h/∂y down the rows) at texel centres.
template <class F, class G>
AnalyticError analytic_error(NormalOptions o, int w, int h, F&& f, G&& grad, double min_grad) {
    o.height_range = o.scale = 1, o.texel_size = o.tile_size = 0;
    o.encoding = NormalEncoding::float32, o.output = NormalOutput::normal, o.type.reset();
    Image img(w, h, 1, DataType::float32);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.row<float>(y)[x] = float(f(x, y));
    const Wrap clamp;
    o.wrap = clamp;
    const Image n = height_to_normal(img, o).image;
    const DerivativeTaps t = derivative_taps(o.kernel, o.sigma);
    std::vector<float> gx(std::size_t(w) * h), gy(gx.size());
    height_gradient(img.row<float>(0), w, h, t, clamp, gx.data(), gy.data());
    const double vsign = o.convention == NormalConvention::gl ? 1 : -1;
    AnalyticError a;
    const int m = t.radius + 1;  // clamped edges are not the kernel's accuracy
    for (int y = m; y < h - m; ++y)
        for (int x = m; x < w - m; ++x) {
            const auto [ex, ey] = grad(double(x), double(y));
            const float* p = n.row<float>(y) + 3 * x;
            a.normal_deg = std::max(a.normal_deg, angle_deg(p[0], p[1], p[2], -ex, vsign * ey, 1));
            if (std::hypot(ex, ey) < min_grad) continue;
            const std::size_t i = std::size_t(y) * w + x;
            const double d = std::atan2(gy[i], gx[i]) - std::atan2(ey, ex);
            a.direction_deg = std::max(a.direction_deg, std::abs(std::remainder(d, 2 * M_PI)) * 180 / M_PI);
        }
    return a;
}

}  // namespace

AnalyticError analytic_wave_error(const NormalOptions& o, double w) {
    AnalyticError worst;
    for (double deg = 0; deg <= 90; deg += 7.5) {  // the other quadrants mirror these
        const double th = deg * M_PI / 180, c = std::cos(th), s = std::sin(th), A = 0.5 / w;
        const AnalyticError a = analytic_error(
            o, 40, 40, [&](double x, double y) { return A * std::sin(w * (x * c + y * s)); },
            [&](double x, double y) {
                const double g = A * w * std::cos(w * (x * c + y * s));
                return std::pair{g * c, g * s};
            },
            0.1);
        worst.normal_deg = std::max(worst.normal_deg, a.normal_deg);
        worst.direction_deg = std::max(worst.direction_deg, a.direction_deg);
    }
    return worst;
}

AnalyticError analytic_bump_error(const NormalOptions& o, double s) {
    const double cx = 23.5, cy = 24.5, A = 2;
    auto f = [&](double x, double y) { return A * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * s * s)); };
    return analytic_error(
        o, 48, 48, f, [&](double x, double y) { return std::pair{-(x - cx) / (s * s) * f(x, y), -(y - cy) / (s * s) * f(x, y)}; },
        0.02);
}

Json check_analytic(const NormalOptions& o) {
    Json waves = Json::array();
    for (double w : {0.2, 0.4, 0.8, 1.2}) {
        const AnalyticError e = analytic_wave_error(o, w);
        waves.push_back({{"omega_rad_per_texel", w}, {"max_normal_deg", e.normal_deg}, {"max_direction_deg", e.direction_deg}});
    }
    const AnalyticError b = analytic_bump_error(o);
    return {{"kernel", to_string(o.kernel)},
            {"waves", waves},
            {"bump_sigma5", {{"max_normal_deg", b.normal_deg}, {"max_direction_deg", b.direction_deg}}}};
}

namespace {

Json input_json(const std::string& input, const ImageSpec& s) {
    return {{"path", input}, {"width", s.width}, {"height", s.height}, {"channels", s.channels},
            {"type", to_string(s.original_type)}};
}

Json settings_json(const NormalOptions& no, double strength, Wrap wrap, DataType type) {
    return {{"kernel", to_string(no.kernel)},         {"sigma", no.sigma},
            {"strength", strength},                   {"wrap", to_string(wrap)},
            {"convention", to_string(no.convention)}, {"encoding", to_string(no.encoding)},
            {"channel", to_string(no.channel)},       {"output", to_string(no.output)},
            {"type", to_string(type)}};
}

// The report's end, both paths: throughput, quantization, warnings, the analytic check, peak.
void finish_report(Json& rep, const MakeNormalOptions& o, const ImageSpec& in, double conv_s,
                   const std::vector<std::string>& warnings) {
    const NormalOptions& no = o.normal;
    rep["throughput_mpixel_s"] = conv_s > 0 ? double(in.width) * in.height / 1e6 / conv_s : 0.0;
    rep["quantization_tilt_deg"] = quantization_tilt_degrees(no, in.width, in.original_type);
    rep["warnings"] = warnings;
    if (o.check_analytic) {
        if (no.output == NormalOutput::normal)
            rep["analytic"] = check_analytic(no);
        else
            rep["analytic"] = "not applicable: the output is not a normal map";
    }
}

// The streamed run, or nullopt for the in-memory one (MakeNormalOptions::streaming).
std::optional<JobResult> run_streamed(const std::string& input, const std::string& output, const MakeNormalOptions& o) {
    if (o.streaming == Streaming::off) return std::nullopt;
    const bool can = o.fix_nan == FixNan::none && !o.color;
    if (o.streaming == Streaming::on && !can)
        throw UsageError("a streamed mknormal repairs no non-finite heights and converts no colour space");
    if (!can) return std::nullopt;  // a pipe is spooled to disk once (RowReader): it streams too
    ReadOptions ro = o.read;
    ro.colorspace = ColorSpace::raw;
    double whole = 0;
    if (o.streaming == Streaming::auto_) {  // the in-memory set: heights as read, as floats, the output
        ReadOptions probe = ro;
        probe.max_memory = SIZE_MAX;
        const ImageSpec s = probe_image(input, probe).spec;
        const NormalPlan p = plan_normals(s, s.original_type, o.normal);
        whole = double(s.width) * s.height * (s.channels * type_size(s.original_type) + 4.0 + p.spec.channels * type_size(p.type));
        if (!streams(o.streaming, whole, o.read.max_memory)) return std::nullopt;
    }
    Stopwatch total;
    auto in = RowReader::open(input, ro);
    in = read_ahead(std::move(in));
    NormalPlan plan = plan_normals(in->spec(), in->storage(), o.normal);
    stamp_build_key(plan.spec, o.build_key, output);
    const auto writer = row_writer_bytes(output, plan.spec, plan.type, o.write);
    if (!writer && o.streaming == Streaming::on)
        throw UsageError("a streamed mknormal writes scanline OpenEXR (zip, zips or none), TIFF strips "
                         "(zip, none or lzw) or PNG, not '" + output + "'");
    if (!writer || (!in->streamed() && o.streaming == Streaming::auto_)) return std::nullopt;
    const std::size_t set = detail::streamed_normal_bytes(*in, plan, *writer);
    require_memory(input, double(set), o.read.max_memory, "streaming");
    auto out = RowWriter::create(output, plan.spec, plan.type, o.write);
    Stopwatch sw;
    detail::write_normals_streamed(input, o, *in, plan, *out);
    const double conv_s = sw.seconds();
    JobResult res;
    for (const std::string& w : plan.warnings) res.warn(WarningKind::quantization, w);
    Json& rep = res.report;
    rep["input"] = input_json(input, in->spec());
    rep["repaired_nonfinite"] = 0;
    rep["settings"] = settings_json(o.normal, plan.strength, plan.wrap, plan.type);
    rep["output"] = output;
    rep["seconds"] = {{"read", 0.0}, {"convert", conv_s}, {"write", 0.0}, {"total", total.seconds()}};
    finish_report(rep, o, in->spec(), conv_s, plan.warnings);
    if (o.measure && o.normal.output == NormalOutput::normal)
        rep["error_vs_double"] = "not measured: the image was streamed (it needs the whole height map)";
    rep["streamed"] = true;
    rep["working_set_bytes"] = set;
    rep["peak_mib"] = peak_memory_mib();
    return res;
}

}  // namespace

JobResult run_mknormal(const std::string& input, const std::string& output, const MakeNormalOptions& o) {
    refuse_overwriting_input({input}, output);
    if (auto r = run_streamed(input, output, o)) return std::move(*r);
    JobResult res;
    Json& rep = res.report;
    Stopwatch total, sw;
    ReadOptions ro = o.read;
    ro.colorspace = ColorSpace::raw;
    Image src = read_image(input, ro);
    if (o.color) {
        src = to_working(o.color, std::move(src));
        src.spec().colorspace = ColorSpace::raw;  // decoded light, filtered as heights (data)
    }
    std::size_t repaired = 0;
    if (o.fix_nan != FixNan::none) src = repair_nonfinite(src, o.fix_nan, repaired);
    const double read_s = sw.seconds();
    rep["input"] = input_json(input, src.spec());
    rep["repaired_nonfinite"] = repaired;
    sw.reset();
    NormalResult nr;
    try {
        nr = height_to_normal(src, o.normal);
    } catch (const Error& e) {
        throw Error(input, e);
    }
    const double conv_s = sw.seconds();
    for (const std::string& w : nr.warnings) res.warn(WarningKind::quantization, w);  // the kernel's only kind
    rep["settings"] = settings_json(o.normal, nr.strength, nr.wrap, nr.image.storage());
    sw.reset();
    stamp_build_key(nr.image.spec(), o.build_key, output);
    write_image(output, nr.image, o.write);
    const double write_s = sw.seconds();
    rep["output"] = output;
    rep["seconds"] = {{"read", read_s}, {"convert", conv_s}, {"write", write_s}, {"total", total.seconds()}};
    finish_report(rep, o, src.spec(), conv_s, nr.warnings);
    if (o.measure && o.normal.output == NormalOutput::normal)
        rep["error_vs_double"] = normal_angle_error(nr.image, src, o.normal, nr.wrap);
    rep["streamed"] = false;
    rep["working_set_bytes"] = double(src.bytes()) + double(nr.image.bytes()) + double(src.width()) * src.height() * 4.0;
    rep["peak_mib"] = peak_memory_mib();
    return res;
}

}  // namespace parvo
