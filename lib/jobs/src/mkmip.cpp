#include <parvo/mkmip.h>

#include "mkmip_internal.h"

#include <cctype>

#include <parvo/batch_tools.h>
#include <parvo/build_key.h>
#include <parvo/color.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace parvo {

ErrorStats level_error(const Image& level, const std::vector<double>& ref) {
    const std::size_t n = std::size_t(level.width()) * level.channels();
    if (ref.size() != n * level.height()) throw Error("reference and level sizes differ");
    std::vector<double> row(n);
    std::vector<float> rowf(n);
    ErrorStats total;
    double sq = 0, abs = 0;
    for (int y = 0; y < level.height(); ++y) {
        load_linear_row(level, y, row.data());
        for (std::size_t i = 0; i < n; ++i) rowf[i] = float(row[i]);
        const ErrorStats e = compare(rowf.data(), ref.data() + y * n, n);
        sq += e.rmse * e.rmse * double(e.samples);
        abs += e.mean_abs * double(e.samples);
        total.samples += e.samples;
        total.nonfinite += e.nonfinite;
        total.max_abs = std::max(total.max_abs, e.max_abs);
    }
    total.rmse = total.samples ? std::sqrt(sq / double(total.samples)) : 0;
    total.mean_abs = total.samples ? abs / double(total.samples) : 0;
    total.psnr = total.rmse > 0 ? 20 * std::log10(1.0 / total.rmse) : std::numeric_limits<double>::infinity();
    return total;
}

namespace {

Json level_json(const Image& lv, int level, double seconds) {
    Json j;
    j["level"] = level;
    j["width"] = lv.width();
    j["height"] = lv.height();
    j["seconds"] = seconds;
    return j;
}

// Levels are filtered into the type the file will hold, so nothing is rounded twice: -d's type,
// or float where the source is half but the format is not EXR (as maketx's .tx: OIIO's TIFF
// writer widens half to float unless asked; `-d half` stores half TIFFs).
DataType level_storage(DataType source, const std::string& output, const TextureWriteOptions& w) {
    if (w.type) return *w.type == DataType::float64 ? DataType::float32 : *w.type;
    std::string ext = output.substr(std::min(output.size(), output.rfind('.') + 1));
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return source == DataType::half && ext != "exr" ? DataType::float32 : source;
}

// A stored level's error; with a config, measured after converting it back to scene_linear.
ErrorStats color_level_error(const ColorConversion& c, const Image& level, const std::vector<double>& ref) {
    return c ? level_error(stored_to_working(c, level), ref) : level_error(level, ref);
}

// Every RIP level (lx, ly): size, time and, measured, its error against the direct double
// reference of that size, beside the other construction's (a RIP level is a MIP step along
// each axis, so a cascade drifts the same way).
Json rip_levels_json(const RipMap& r, const Image& source, const PyramidOptions& po, const MakeTextureOptions& o,
                     Json& rep) {
    const bool measure = o.measure;
    RipMap other;
    if (measure) {
        PyramidOptions q = po;
        q.construction = cascades(po) ? Construction::direct : Construction::cascade;
        q.progress = nullptr;
        Stopwatch so;
        other = build_rip(source, q);
        rep[cascades(po) ? "direct_build_seconds" : "cascade_build_seconds"] = so.seconds();
    }
    Json out = Json::array();
    for (int ly = 0; ly < r.ny; ++ly)
        for (int lx = 0; lx < r.nx; ++lx) {
            const Image& lv = r.at(lx, ly);
            Json j = {{"lx", lx}, {"ly", ly}, {"width", lv.width()}, {"height", lv.height()},
                      {"seconds", r.seconds[std::size_t(ly) * r.nx + lx]}};
            if (measure) {
                PyramidOptions ro = po;
                if (lx == 0 && ly == 0) ro.sharpen = 0;  // the source
                const auto ref = resample_reference(source, lv.width(), lv.height(), ro);
                j["error"] = to_json(color_level_error(o.color, lv, ref));
                Image ol = other.at(lx, ly);
                if (o.color) from_working(o.color, ol, lv.storage());  // stored as the output is
                j[cascades(po) ? "direct_error" : "cascade_error"] = to_json(color_level_error(o.color, ol, ref));
            }
            out.push_back(j);
        }
    return out;
}

}  // namespace

Json input_json(const std::string& input, const ImageSpec& spec) {
    return {{"path", input},
            {"width", spec.width},
            {"height", spec.height},
            {"channels", spec.channels},
            {"type", to_string(spec.original_type)},
            {"colorspace", to_string(spec.colorspace)}};
}

// The pyramid options as built: level storage from the output, level 0 kept where it can be.
PyramidOptions level_options(DataType source, const std::string& output, const MakeTextureOptions& o,
                             bool streamed) {
    PyramidOptions po = o.pyramid;
    if (!po.storage) po.storage = level_storage(source, output, o.write);
    // A half source in a float TIFF, or a float one in a half TIFF (-d half): the TIFF writer
    // converts level 0 tile by tile, to the same values, without a full-size copy (201 MiB for
    // 4096² RGB widened; as much for bump slopes narrowed to half; the streamed writer widens only).
    const bool widen = source == DataType::half && po.storage == DataType::float32,
               narrow = !streamed && source == DataType::float32 && po.storage == DataType::half &&
                        o.write.type == DataType::half;
    po.keep_level0 =
        o.write.layout == Layout::mip && (widen || narrow) && file_extension(output) != "exr" && output != "-";
    return po;
}

Json settings_json(const PyramidOptions& po, const MakeTextureOptions& o) {
    Json j = {{"filter", to_string(po.filter)},  {"rounding", to_string(po.rounding)},
              {"wrap", to_string(po.wrap)},      {"construction", cascades(po) ? "cascade" : "direct"},
              {"layout", to_string(o.write.layout)}, {"fixnan", to_string(po.fix_nan)},
              {"highlight_compression", po.highlight_compress}, {"sharpen", std::stod(fmt::format("{:g}", po.sharpen))}};
    if (o.file_wrap) j["file_wrap"] = to_string(*o.file_wrap);
    return j;
}

namespace {

// A lat-long map's pyramid (po.solid_angle_rows: each texel the solid-angle mean of what it
// covers). With OpenEXR's border-sampled edges, the levels stay float until the border is set,
// so that they are rounded to the file's type once; level 0 stays the source.
Pyramid build_latlong(Image&& src, const PyramidOptions& po, bool border) {
    if (!border) return build_mip(std::move(src), po);
    PyramidOptions q = po;
    q.storage = DataType::float32, q.keep_level0 = true;
    Pyramid p = build_mip(std::move(src), q);
    const DataType st = po.storage ? *po.storage : p.levels[0].storage();
    for (std::size_t k = 0; k < p.levels.size(); ++k) {
        Image& lv = p.levels[k];
        if (k == 0 && p.first_level == 0) {
            if (lv.storage() != st && !po.keep_level0) lv = lv.converted(st);
            continue;
        }
        latlong_border(lv);
        if (st != DataType::float32) lv = lv.converted(st);
    }
    return p;
}

Pyramid build_levels(Image&& src, const PyramidOptions& po, const MakeTextureOptions& o, Json& settings) {
    if (o.latlong) return build_latlong(std::move(src), po, o.latlong_border);
    if (!o.normal_map) return build_mip(std::move(src), po);
    NormalMipOptions no = o.normal;
    no.pyramid = po;
    Pyramid p = build_normal_mip(src, no);
    settings["normal_map"] = {{"roughness", to_string(no.roughness)},
                              {"specular_power", no.specular_power},
                              {"encoding", to_string(no.encoding ? *no.encoding : guess_encoding(src))}};
    return p;
}

// Every level against a reference filtered directly from `original` in double precision; the
// other construction timed and measured the same way, and o.compare_with's levels too.
void measure_levels(const Pyramid& p, const Image& original, const PyramidOptions& po, const MakeTextureOptions& o,
                    Json& levels, Json& rep) {
    PyramidOptions other = po, plain = po;
    plain.sharpen = 0;  // level 0 is the source
    other.construction = cascades(po) ? Construction::direct : Construction::cascade;
    other.progress = nullptr;
    Stopwatch so;
    Pyramid q = build_mip(original, other);
    const double other_s = so.seconds();
    Pyramid cmp;
    if (!o.compare_with.empty()) cmp = read_pyramid(o.compare_with);
    for (std::size_t k = 0; k < p.levels.size(); ++k) {
        const Image& lv = p.levels[k];
        const bool source = k == 0 && p.first_level == 0;
        const auto ref = resample_reference(original, lv.width(), lv.height(), source ? plain : po);
        levels[k]["error"] = to_json(color_level_error(o.color, lv, ref));
        Image other_level = q.levels[k];
        if (o.color) from_working(o.color, other_level, lv.storage());  // stored as the output is
        levels[k][cascades(po) ? "direct_error" : "cascade_error"] = to_json(color_level_error(o.color, other_level, ref));
        const std::size_t ck = std::size_t(p.first_level) + k;
        if (ck < cmp.levels.size() && cmp.levels[ck].width() == lv.width() && cmp.levels[ck].height() == lv.height() &&
            cmp.levels[ck].channels() == lv.channels()) {
            Image c = std::move(cmp.levels[ck]);
            c.spec().colorspace = lv.spec().colorspace;  // judge it the way it will be sampled
            c.spec().alpha_channel = lv.spec().alpha_channel;
            c.spec().alpha_premultiplied = lv.spec().alpha_premultiplied;
            levels[k]["compare_error"] = to_json(color_level_error(o.color, c, ref));
        }
    }
    rep[cascades(po) ? "direct_build_seconds" : "cascade_build_seconds"] = other_s;
    if (!o.compare_with.empty()) rep["compare_with"] = o.compare_with;
}

// With a config: the source into scene_linear float, levels filtered in float (each converted
// to color.to afterwards); data spaces stay as they are.
void to_working_levels(const ColorConversion& c, Image& src, PyramidOptions& po, Json& rep) {
    rep["input"]["colorspace"] = c.from;
    rep["settings"]["colorconvert"] = {{"config", c.config->path()}, {"from", c.from}, {"to", c.to},
                                       {"working", c.data() ? c.from : c.config->scene_linear()}};
    if (c.data()) return;
    Stopwatch sw;
    src = to_working(c, std::move(src));
    // Levels in another space than scene_linear stay float until converted; in scene_linear itself
    // they are filtered straight into the output type, as without a config.
    if (c.to != c.config->scene_linear()) po.storage = DataType::float32;
    po.keep_level0 = true;  // the float level 0 is narrowed by from_working
    rep["settings"]["colorconvert"]["seconds_in"] = sw.seconds();
}

// The input is level k of a full_size chain: the pyramid's levels move k levels down it.
void place_in_chain(Pyramid& p, const std::array<int, 2>& full, const std::string& input) {
    for (int k = 0; k <= 30; ++k) {
        const int w = level_size(full[0], k, p.rounding), h = level_size(full[1], k, p.rounding);
        if (w == p.full_width && h == p.full_height) {
            p.first_level += k, p.full_width = full[0], p.full_height = full[1];
            return;
        }
        if (w == 1 && h == 1) break;
    }
    throw UsageError(fmt::format("{}: a {}x{} image is no level of a {}x{} texture", input, p.full_width, p.full_height,
                                 full[0], full[1]));
}

struct Timed {
    double build_s = 0, write_s = 0, sharpen_s = 0;  // sharpen_s: part of build_s
};

Timed make_rip(const std::string& input, const std::string& output, Image&& src, const Image& original,
               const PyramidOptions& po, DataType stored, const MakeTextureOptions& o, Json& rep) {
    Timed t;
    Stopwatch sw;
    RipMap r;
    try {
        r = build_rip(std::move(src), po);
    } catch (const Error& e) {
        throw Error(input, e);
    }
    if (o.color) {
        for (Image& level : r.levels) from_working(o.color, level, stored);
        restate_hints(r.levels[0], o);
    }
    t.build_s = sw.seconds();
    t.sharpen_s = r.sharpen_seconds;
    sw.reset();
    if (o.file_wrap) r.wrap = *o.file_wrap;
    stamp_build_key(r.levels[0].spec(), o.build_key, output);
    write_rip(output, r, o.write);
    t.write_s = sw.seconds();
    rep["levels"] = {{"x", r.nx}, {"y", r.ny}, {"rip", rip_levels_json(r, original, po, o, rep)}};
    return t;
}

Timed make_mip(const std::string& input, const std::string& output, Image&& src, const Image& original,
               const PyramidOptions& po, DataType stored, const MakeTextureOptions& o, Json& rep) {
    Timed t;
    Stopwatch sw;
    Pyramid p;
    try {
        p = build_levels(std::move(src), po, o, rep["settings"]);
    } catch (const Error& e) {
        throw Error(input, e);
    }
    if (o.full_size) place_in_chain(p, *o.full_size, input);
    if (o.color) {
        Stopwatch cs;
        for (Image& level : p.levels) from_working(o.color, level, stored);
        restate_hints(p.levels[0], o);
        rep["settings"]["colorconvert"]["seconds_out"] = cs.seconds();
    }
    if (o.file_wrap) p.wrap = *o.file_wrap;
    if (o.region)
        for (Image& level : p.levels) zero_outside(level, *o.region, po.wrap);
    t.build_s = sw.seconds();
    t.sharpen_s = p.sharpen_seconds;
    sw.reset();
    stamp_build_key(p.levels[0].spec(), o.build_key, output);
    write_pyramid(output, p, o.write);
    t.write_s = sw.seconds();
    Json levels = Json::array();
    for (std::size_t k = 0; k < p.levels.size(); ++k)
        levels.push_back(level_json(p.levels[k], p.first_level + int(k), p.seconds[k]));
    if (o.measure && !o.normal_map) measure_levels(p, original, po, o, levels, rep);
    rep["levels"] = levels;
    return t;
}

// The six bump-slope channels of a height map, as the image to build the pyramid of.
Image bump_slopes(const std::string& input, const Image& height, NormalOptions n, JobResult& res, Json& rep) {
    Stopwatch sw;
    n.output = NormalOutput::bumpslopes;
    NormalResult r;
    try {
        r = height_to_normal(height, n);
    } catch (const Error& e) {
        throw Error(input, e);
    }
    for (const std::string& w : r.warnings) res.warn(WarningKind::quantization, w);
    rep["bumpslopes"] = {{"strength", r.strength}, {"wrap", to_string(r.wrap)}, {"seconds", sw.seconds()}};
    return std::move(r.image);
}

}  // namespace

namespace {

// --latlong's settings: periodic in s, clamped in t, and OpenEXR's border-sampled edges.
MakeTextureOptions latlong_options(const MakeTextureOptions& given, const std::string& output) {
    MakeTextureOptions o = given;
    if (!o.latlong) return o;
    if (o.write.layout != Layout::mip || o.normal_map || o.bumpslopes)
        throw UsageError("a lat-long environment map is a MIP pyramid of an image (no RIP, normal map or bump slopes)");
    o.pyramid.wrap = Wrap{WrapMode::periodic, WrapMode::clamp};
    o.file_wrap.reset();
    o.latlong_border = file_extension(output) == "exr" || (output == "-" && (o.write.format.empty() || o.write.format == "exr"));
    return o;
}

void check_latlong(const std::string& input, const Image& src) {
    if (src.spec().colorspace == ColorSpace::srgb)
        throw Error(input, "a lat-long map is filtered by solid angle in linear values: this image is sRGB-encoded");
    if (src.spec().alpha_channel >= 0 && !src.spec().alpha_premultiplied)
        throw Error(input, "a lat-long map is filtered by solid angle: its alpha must be associated");
}

// --prman's tiles for the levels' type, before OpenEXR stores 8 and 16 bits as half (maketx's
// set_prman_options); a 16-bit TIFF would have to be signed.
void prman_tiles(TextureWriteOptions& w, DataType stored, const std::string& output) {
    const bool exr = (output == "-" ? w.format : file_extension(output)) == "exr";
    if (stored == DataType::uint16 && !exr)
        throw UsageError("--prman: PRMan's 16-bit textures are signed (maketx writes int16), a type parvo does not store");
    if (stored == DataType::uint8) w.tile = 64, w.tile_h = 64;
    if (stored == DataType::uint16) w.tile = 64, w.tile_h = 32;
    if (stored == DataType::half || stored == DataType::float32) w.tile = 32, w.tile_h = 32;
}

}  // namespace

JobResult run_mkmip(const std::string& input, const std::string& output, const MakeTextureOptions& given) {
    MakeTextureOptions o = latlong_options(given, output);
    if (o.prman && o.write.layout != Layout::mip) throw UsageError("PRMan's textures are MIP files (no other layout)");
    refuse_overwriting_input({input}, output);
    if (o.normal_map && o.write.layout == Layout::rip) throw UsageError("a normal map makes MIP pyramids, not RIP maps");
    if (auto streamed = run_mkmip_streamed(input, output, o)) return std::move(*streamed);
    Json rep;
    Stopwatch total, sw;
    if (o.normal_map && o.pyramid.sharpen > 0)
        throw UsageError("a normal map's levels are renormalized, not sharpened");
    if (o.normal_map && o.bumpslopes) throw UsageError("a height map for bump slopes is not a normal map");
    ReadOptions ro = o.read;
    if (o.normal_map || o.bumpslopes) ro.colorspace = ColorSpace::raw;  // normals and heights are data
    if ((o.normal_map || o.bumpslopes) && o.color && !o.color.data())
        throw UsageError("normals and heights are data: '" + o.color.from + "' is a colour space");
    if (o.color) ro.colorspace = ColorSpace::raw;  // the values as stored: the config decodes them
    Image src = read_image(input, ro);
    src.spec().metadata.erase("parvo:colorspace");  // the input's own name is not the output's
    erase_build_key(src.spec());  // the input's record is not the output's
    const double read_s = sw.seconds();
    rep["input"] = input_json(input, src.spec());
    const std::size_t working_set = predict_mkmip(src.spec(), output, o);
    JobResult res;
    if (o.bumpslopes) src = bump_slopes(input, src, o.bump, res, rep);
    sw.reset();
    rep["source"] = prepare_source(src, o);
    rep["source"]["seconds"] = sw.seconds();
    if (o.latlong) check_latlong(input, src);
    if (o.latlong_border) latlong_border(src);  // after the fingerprint, as maketx
    PyramidOptions po = level_options(src.storage(), output, o);
    rep["settings"] = settings_json(po, o);
    DataType stored = *po.storage;
    if (o.prman) prman_tiles(o.write, stored, output);  // by the type asked for, as maketx
    if (o.color && !o.color.data() && !o.write.type && is_integer(stored) &&
        (output == "-" ? o.write.format : file_extension(output)) == "exr")
        po.storage = stored = DataType::half;  // as maketx: OpenEXR holds no 8/16-bit levels; no rounding to them first
    if (o.prman || o.prman_metadata)
        rep["settings"]["prman"] = {{"tile", {o.write.tile, o.write.tile_h > 0 ? o.write.tile_h : o.write.tile}},
                                    {"planar", o.prman && file_extension(output) != "exr" ? "separate" : "contig"},
                                    {"metadata", true}};
    if (o.color) to_working_levels(o.color, src, po, rep);
    po.solid_angle_rows = o.latlong;  // and the reference weights its rows the same way
    const Image original = !o.measure ? Image() : src;
    const Timed t = o.write.layout == Layout::rip
                        ? make_rip(input, output, std::move(src), original, po, stored, o, rep)
                        : make_mip(input, output, std::move(src), original, po, stored, o, rep);
    rep["output"] = output;
    rep["seconds"] = {{"read", read_s}, {"build", t.build_s}, {"write", t.write_s}, {"total", total.seconds()}};
    if (po.sharpen > 0) rep["seconds"]["sharpen"] = t.sharpen_s;
    rep["peak_mib"] = peak_memory_mib();
    rep["streamed"] = false;
    rep["working_set_bytes"] = working_set;
    res.report = std::move(rep);
    return res;
}

void zero_outside(Image& img, const std::array<double, 4>& region, const Wrap& wrap) {
    // keep[i]: texel i's extent [i/n, (i+1)/n] meets [lo, hi] (closed: conservative).
    auto keep = [](int n, double lo, double hi, WrapMode m) {
        std::vector<char> k(std::size_t(n), 0);
        if (m == WrapMode::periodic && hi - lo >= 1) k.assign(std::size_t(n), 1);
        for (int i = 0; i < n; ++i) {
            const double a = double(i) / n, b = double(i + 1) / n;
            if (m == WrapMode::periodic) {
                const double s = lo - std::floor(lo), e = s + (hi - lo);
                k[std::size_t(i)] |= (a <= e && b >= s) || (a <= e - 1 && b >= s - 1);
            } else if (m == WrapMode::mirror) {
                k[std::size_t(i)] = 1;  // folded coordinates: not worth the bookkeeping
            } else {
                k[std::size_t(i)] = a <= std::clamp(hi, 0.0, 1.0) && b >= std::clamp(lo, 0.0, 1.0);
            }
        }
        return k;
    };
    const auto kx = keep(img.width(), region[0], region[2], wrap.s), ky = keep(img.height(), region[1], region[3], wrap.t);
    const int nc = img.channels();
    std::vector<float> row(std::size_t(img.width()) * nc);
    for (int y = 0; y < img.height(); ++y) {
        if (ky[std::size_t(y)] && std::all_of(kx.begin(), kx.end(), [](char c) { return c != 0; })) continue;
        img.get_row(y, row.data());
        for (int x = 0; x < img.width(); ++x)
            if (!ky[std::size_t(y)] || !kx[std::size_t(x)])
                for (int c = 0; c < nc; ++c) row[std::size_t(x) * nc + c] = 0;
        img.set_row(y, row.data());
    }
}

}  // namespace parvo
