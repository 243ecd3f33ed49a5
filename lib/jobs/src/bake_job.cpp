// The bake job (bake_job.h): output checks, the mesh, the memory cap, one bake, its files, the report.
#include <parvo/bake_job.h>

#include <parvo/error.h>
#include <parvo/json.h>
#include <parvo/pyramid.h>
#include <parvo/report.h>
#include <parvo/stream.h>
#include <parvo/volume.h>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

namespace parvo {

namespace {

DataType default_type(const std::string& out) {
    const std::string e = file_extension(out);
    if (e == "exr") return DataType::half;
    if (e == "hdr" || e == "pfm" || e == "vdb") return DataType::float32;
    if (e == "tif" || e == "tiff") return DataType::uint16;
    return DataType::uint8;
}

// Worker threads this bake may use: the active limit (cli's -j sets one), at most the cores.
int threads_in_use() {
    const std::size_t allowed = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    return int(std::min<std::size_t>(allowed, std::size_t(tbb::info::default_concurrency())));
}

// What is checked before anything is read or allocated, in the order the tools always did.
struct Plan {
    bool volume = false, stack = false;
    std::string ext;  // the output's format
    std::vector<int> resolution;
};

Plan plan(const BakeJobOptions& o) {
    Plan p;
    p.volume = o.depth > 0;
    p.resolution = p.volume ? std::vector<int>{o.width, o.height, o.depth} : std::vector<int>{o.width, o.height};
    p.ext = o.output != "-" ? file_extension(o.output) : o.format.empty() ? "png" : o.format;
    p.stack = o.output.find('%') != std::string::npos;
    if (p.volume && p.ext != "vdb" && !p.stack)
        throw UsageError("a volume (WxHxD) is written as .vdb or as slices named with %d, not '" + o.output + "'");
    if (!p.volume && (p.ext == "vdb" || p.stack))
        throw UsageError("'" + o.output + "' is a volume output: give the resolution as WxHxD");
    if (p.stack) slice_path(o.output, 0);  // checks the pattern before any work
    return p;
}

// The surface to bake, with the mesh (loaded into `mesh`) when one is named.
Surface surface_of(const BakeJobOptions& o, const Plan& p, std::unique_ptr<Mesh>& mesh, JobResult& res) {
    Surface s = o.surface;
    if (!o.mesh.empty()) {
        refuse_overwriting_input({o.mesh}, o.output);
        mesh = std::make_unique<Mesh>(read_obj(o.mesh));
        s.kind = SurfaceKind::mesh;
        s.mesh = mesh.get();
        if (mesh->faces_without_uv)
            res.warn(WarningKind::skipped, fmt::format("{}: {} faces without UVs skipped", o.mesh, mesh->faces_without_uv));
    } else if (s.kind == SurfaceKind::mesh && !s.mesh) {
        throw UsageError("a mesh surface needs an OBJ mesh file with UVs");
    }
    if (p.volume && s.kind != SurfaceKind::plane)
        throw UsageError("a volume bakes its box: surfaces apply to 2D textures only");
    return s;
}

// The baked texels (volumes as float), refused before anything is allocated.
void check_memory(const BakeJobOptions& o, const Plan& p, DataType type, int channels) {
    const double texels = double(o.width) * o.height * (p.volume ? o.depth : 1);
    std::string res = o.resolution_text;
    if (res.empty()) res = fmt::format("{}", fmt::join(p.resolution, "x"));
    require_memory(o.output == "-" ? "<stdout>" : o.output,
                   texels * channels * (p.volume ? 4.0 : double(type_size(type))), o.max_memory,
                   fmt::format("{} {} of {} channel{}", p.volume ? "a volume" : "an image", res, channels,
                               channels > 1 ? "s" : ""));
}

// A strip's report into the bake's (`rep` set from the first strip, samples and seconds zeroed).
void merge_strip(BakeReport& rep, const BakeReport& r) {
    if (r.footprint_min < rep.footprint_min) rep.footprint_min = r.footprint_min, rep.bands = r.bands, rep.octaves_max = r.octaves_max;
    if (r.footprint_max > rep.footprint_max) rep.footprint_max = r.footprint_max, rep.octaves_min = r.octaves_min;
    rep.samples += r.samples, rep.seconds += r.seconds;
}

// Rows of a streamed bake: about 1 MiB of float texels, at least 16 rows.
int strip_rows(int width, int height, int channels) {
    return std::min(height, std::max(16, int((std::size_t(1) << 20) / (std::size_t(width) * channels * 4))));
}

// What a streamed bake holds besides the writer: a strip in float and as stored, and the
// bake's per-texel surface state (position, footprint: 5 doubles) for the strip.
double strip_bytes(const BakeJobOptions& o, DataType type, int channels) {
    const double strip = double(o.width) * strip_rows(o.width, o.height, channels);
    return strip * (channels * (4.0 + double(type_size(type))) + 40.0);
}

// The whole bake's spec from a strip's (its windows span the strip's rows).
ImageSpec whole_spec(ImageSpec s, int height) {
    for (Window* w : {&s.data_window, &s.display_window})
        if (w->height == s.height) w->height = height;
    s.height = height;
    return s;
}

// The grid baked strip by strip into a RowWriter made from the first strip's spec: the rows
// bake_image gives for the whole grid (the first strip's reference check stands for the bake).
void bake_streamed(const BakeJobOptions& o, const Solid& solid, const Surface& surface, BakeOptions bake,
                   const WriteOptions& wo, BakeReport& rep) {
    const int strip = strip_rows(o.width, o.height, bake.ramp ? 3 : 1);
    const auto progress = bake.progress;
    std::unique_ptr<RowWriter> out;
    for (int y0 = 0; y0 < o.height; y0 += strip) {
        const int rows = std::min(strip, o.height - y0);
        bake.row0 = y0, bake.rows = rows;
        if (progress) bake.progress = [&, y0, rows](double f) { progress((y0 + f * rows) / o.height); };
        BakeReport r;
        const Image part = bake_image(solid, surface, bake, &r);
        if (!out) {
            out = RowWriter::create(o.output, whole_spec(part.spec(), o.height), part.storage(), wo);
            rep = r, rep.samples = 0, rep.seconds = 0;
            bake.reference_samples = 1;
        }
        merge_strip(rep, r);
        out->write(part.height(), part.raw());
    }
    rep.samples_per_s = rep.seconds > 0 ? double(rep.samples) / rep.seconds : 0;
    out->close();
}

// The streamed path's working set (strip and writer), or nullopt when the bake or its output
// cannot stream (a mesh, a box level, a colour conversion; an output RowWriter holds whole).
std::optional<double> streamed_set(const BakeJobOptions& o, const Plan& p, const Surface& surface, BakeOptions bake,
                                   const WriteOptions& wo) {
    if (p.volume || surface.kind == SurfaceKind::mesh || o.box_level > 0 || o.color) return std::nullopt;
    bake.width = o.width, bake.height = o.height;
    bake.row0 = 0, bake.rows = 1, bake.reference_samples = 1, bake.progress = nullptr;
    const ImageSpec spec = whole_spec(bake_image(o.solid, surface, bake, nullptr).spec(), o.height);  // one row
    const auto writer = row_writer_bytes(o.output, spec, bake.type, wo);
    if (!writer) return std::nullopt;
    return strip_bytes(o, bake.type, spec.channels) + double(*writer);
}

// Level k of the box pyramid of the full bake, in float: strips of full-density rows (a
// multiple of 2^k, so every 2:1 step stays inside a strip), each through build_mip as mkmip
// builds the whole bake: the same texels, the same box sums in the same order.
Image box_level_image(const Solid& solid, const Surface& surface, BakeOptions bake, int k, BakeReport& rep) {
    const int step = 1 << k;
    if (surface.kind == SurfaceKind::mesh || is_integer(bake.type) || bake.width % step || bake.height % step)
        throw UsageError(fmt::format("a box level {} bake needs sides divisible by {}, a float type and no mesh", k, step));
    PyramidOptions po;
    po.finest = po.coarsest = k;
    po.storage = DataType::float32;
    const int strip = step * std::max(1, 64 / step);
    Image out;
    for (int y0 = 0; y0 < bake.height; y0 += strip) {
        bake.row0 = y0, bake.rows = std::min(strip, bake.height - y0);
        BakeReport r;
        const Pyramid p = build_mip(bake_image(solid, surface, bake, &r), po);
        bake.reference_samples = 1;  // the first strip's check stands for the bake
        const Image& lv = p.levels.at(0);
        if (out.empty()) {
            out = Image(bake.width >> k, bake.height >> k, lv.channels(), DataType::float32);
            out.spec().channel_names = lv.spec().channel_names, out.spec().colorspace = lv.spec().colorspace;
            out.spec().metadata = lv.spec().metadata;
            rep = r, rep.samples = 0, rep.seconds = 0;
        }
        for (int y = 0; y < lv.height(); ++y) out.set_row(y0 / step + y, lv.row<float>(y));
        merge_strip(rep, r);
    }
    rep.samples_per_s = rep.seconds > 0 ? double(rep.samples) / rep.seconds : 0;
    return out;
}

// The bake in the config's output space (see BakeJobOptions::color), stored as `type`.
Image in_output_space(const ColorConversion& c, Image img, DataType type) {
    if (!c.data()) {
        convert_image(*c.config, c.from, c.to, img);
        img.spec().colorspace = c.config->is_linear(c.to) ? ColorSpace::linear : ColorSpace::raw;
    }
    if (img.storage() != type) img = img.converted(type);
    img.spec().metadata["parvo:colorspace"] = c.to;
    return img;
}

void check_color(const BakeJobOptions& o, const Plan& p) {
    if (!o.color) return;
    if (p.volume) throw UsageError("a volume records no colour space name");
    if (o.color.data() == bool(o.bake.ramp))
        throw UsageError(o.bake.ramp ? "a ramp's colours are no data: '" + o.color.to + "' is a data space"
                                     : "a bake without a ramp is data: '" + o.color.to + "' is a colour space");
}

// In memory or streamed (BakeJobOptions::streaming), with the working set it predicts; refuses
// what does not fit max_memory either way.
struct Choice {
    bool streamed = false;
    double working_set = 0;
};

Choice choose(const BakeJobOptions& o, const Plan& p, const Surface& surface, const BakeOptions& bake,
              const WriteOptions& wo) {
    const int channels = bake.ramp ? 3 : 1;
    const double whole = double(o.width) * o.height * (p.volume ? o.depth : 1) * channels *
                         (p.volume ? 4.0 : double(type_size(bake.type)));
    const std::string shown = o.output == "-" ? "<stdout>" : o.output;
    if (o.streaming == Streaming::on) {
        if (p.volume || surface.kind == SurfaceKind::mesh || o.box_level > 0 || o.color)
            throw UsageError("a streamed bake is a plain image: no volume, mesh, box level or colour conversion");
        const auto set = streamed_set(o, p, surface, bake, wo);
        if (!set)
            throw UsageError("a streamed bake writes scanline OpenEXR (zip, zips or none), TIFF strips "
                             "(zip, none or lzw) or PNG, not '" + o.output + "'");
        require_memory(shown, *set, o.max_memory, "streaming");
        return {true, *set};
    }
    if (streams(o.streaming, whole, o.max_memory))
        if (const auto set = streamed_set(o, p, surface, bake, wo)) {
            require_memory(shown, *set, o.max_memory, "streaming");
            return {true, *set};
        }
    check_memory(o, p, bake.type, channels);
    return {false, whole};
}

}  // namespace

void check_bake_output(const BakeJobOptions& o) { plan(o); }

JobResult run_bake(const BakeJobOptions& o) {
    const Plan p = plan(o);
    JobResult res;
    std::unique_ptr<Mesh> mesh;
    const Surface surface = surface_of(o, p, mesh, res);
    BakeOptions bake = o.bake;
    bake.type = o.type ? *o.type : default_type(o.output == "-" ? "x." + p.ext : o.output);
    check_color(o, p);
    WriteOptions wo;
    wo.compression = o.compression;
    wo.format = p.ext;
    if (!p.volume) wo.type = o.box_level > 0 ? DataType::float32 : bake.type;
    const Choice how = choose(o, p, surface, bake, wo);
    const DataType stored = bake.type;
    if (o.color && !o.color.data()) bake.type = DataType::float32;  // converted in float, then stored

    Stopwatch total;
    BakeReport rep;
    std::vector<std::string> files{o.output};
    double write_s = 0;
    if (p.volume) {
        Box box = o.box;
        box.nx = o.width, box.ny = o.height, box.nz = o.depth;
        const Volume v = bake_volume(o.solid, box, bake, &rep);
        Stopwatch sw;
        if (p.stack) files = write_slices(o.output, v, bake.type, wo);
        else write_vdb(o.output, v);
        write_s = sw.seconds();
    } else if (how.streamed) {
        bake.width = o.width, bake.height = o.height;
        bake_streamed(o, o.solid, surface, bake, wo, rep);
    } else {
        bake.width = o.width, bake.height = o.height;
        Image img = o.box_level > 0 ? box_level_image(o.solid, surface, bake, o.box_level, rep)
                                    : bake_image(o.solid, surface, bake, &rep);
        if (o.color) img = in_output_space(o.color, std::move(img), stored);
        Stopwatch sw;
        write_image(o.output, img, wo);
        write_s = sw.seconds();
    }

    Json& j = res.report;
    j["pattern"] = to_string(o.solid.pattern);
    j["noise"] = to_string(o.solid.noise);
    j["seed"] = o.solid.seed;
    j["resolution"] = p.resolution;
    if (o.box_level > 0) j["box_level"] = o.box_level;
    j["kind"] = p.volume ? (p.stack ? "slices" : "vdb") : std::string(to_string(surface.kind));
    j["clamp"] = o.solid.clamp;
    j["threads"] = threads_in_use();
    merge_json(j, to_json(rep));
    j["write_seconds"] = write_s;
    j["streamed"] = how.streamed;
    j["working_set_bytes"] = how.working_set;
    j["seconds_total"] = total.seconds();
    j["outputs"] = files;
    return res;
}

}  // namespace parvo
