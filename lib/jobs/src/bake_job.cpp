// The bake job (bake_job.h): output checks, the mesh, the memory cap, one bake, its files, the report.
#include <parvo/bake_job.h>

#include <parvo/error.h>
#include <parvo/json.h>
#include <parvo/pyramid.h>
#include <parvo/report.h>
#include <parvo/volume.h>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <memory>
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
        if (r.footprint_min < rep.footprint_min) rep.footprint_min = r.footprint_min, rep.bands = r.bands, rep.octaves_max = r.octaves_max;
        if (r.footprint_max > rep.footprint_max) rep.footprint_max = r.footprint_max, rep.octaves_min = r.octaves_min;
        rep.samples += r.samples, rep.seconds += r.seconds;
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

}  // namespace

void check_bake_output(const BakeJobOptions& o) { plan(o); }

JobResult run_bake(const BakeJobOptions& o) {
    const Plan p = plan(o);
    JobResult res;
    std::unique_ptr<Mesh> mesh;
    const Surface surface = surface_of(o, p, mesh, res);
    BakeOptions bake = o.bake;
    bake.type = o.type ? *o.type : default_type(o.output == "-" ? "x." + p.ext : o.output);
    check_memory(o, p, bake.type, bake.ramp ? 3 : 1);
    check_color(o, p);
    const DataType stored = bake.type;
    if (o.color && !o.color.data()) bake.type = DataType::float32;  // converted in float, then stored

    Stopwatch total;
    BakeReport rep;
    std::vector<std::string> files{o.output};
    WriteOptions wo;
    wo.compression = o.compression;
    wo.format = p.ext;
    double write_s = 0;
    if (p.volume) {
        Box box = o.box;
        box.nx = o.width, box.ny = o.height, box.nz = o.depth;
        const Volume v = bake_volume(o.solid, box, bake, &rep);
        Stopwatch sw;
        if (p.stack) files = write_slices(o.output, v, bake.type, wo);
        else write_vdb(o.output, v);
        write_s = sw.seconds();
    } else {
        bake.width = o.width, bake.height = o.height;
        Image img = o.box_level > 0 ? box_level_image(o.solid, surface, bake, o.box_level, rep)
                                    : bake_image(o.solid, surface, bake, &rep);
        wo.type = o.box_level > 0 ? DataType::float32 : stored;
        if (o.color) img = in_output_space(o.color, std::move(img), *wo.type);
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
    j["seconds_total"] = total.seconds();
    j["outputs"] = files;
    return res;
}

}  // namespace parvo
