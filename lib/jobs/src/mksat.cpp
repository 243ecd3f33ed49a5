// The mksat job: read, build, write, report.
#include <parvo/detail/naming.h>

#include <parvo/mksat.h>

#include <parvo/build_key.h>
#include <parvo/error.h>
#include <parvo/report.h>
#include <parvo/sat_stream.h>
#include <parvo/stream.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <fmt/format.h>

namespace parvo {

namespace {

constexpr const char* kBoundsMeaning =
    "entry_error: largest error of any table entry (value units); an integer box sum is off by at most 4x that. "
    "max_exact_area: texels a box may cover and stay exact (exact storage; 0 for float)";

// With a config, the texture values mkmip stores for the same options, read as linear light:
// color.to's values when it is a linear space, else the scene_linear role's.
Image linear_texture(const std::string& input, const MakeSatOptions& opt) {
    ReadOptions ro = opt.read;
    ro.colorspace = ColorSpace::raw;  // the values as stored: the config decodes them
    Image img = to_working(opt.color, read_image(input, ro));
    const ColorConfig& cfg = *opt.color.config;
    if (!opt.color.data() && cfg.is_linear(opt.color.to)) convert_image(cfg, cfg.scene_linear(), opt.color.to, img);
    return img;
}

// The streamed run (MakeSatOptions::streaming, parvo/sat_stream.h), or nullopt for the in-memory one.
std::optional<JobResult> run_streamed(const std::string& input, const std::string& output, const MakeSatOptions& opt) {
    if (opt.streaming == Streaming::off) return std::nullopt;
    if (opt.color && opt.sat.texture_values) {  // OpenColorIO converts whole images (linear_texture)
        if (opt.streaming == Streaming::on)
            throw UsageError("a streamed table of texture values decodes them by the built-in colour spaces, "
                             "not an OpenColorIO conversion");
        return std::nullopt;
    }
    if (opt.streaming == Streaming::auto_) {  // in memory: the image and its table
        ReadOptions probe = opt.read;
        probe.max_memory = SIZE_MAX;
        const ImageSpec s = probe_image(input, probe).spec;
        const DataType summed = opt.sat.texture_values ? DataType::float32 : s.original_type;
        const SatStorage st = opt.sat.storage == SatStorage::automatic ? default_storage(s, summed, opt.sat.order)
                                                                       : opt.sat.storage;
        const double words = st == SatStorage::exact32 || st == SatStorage::float32 ? 4 : st == SatStorage::exact128 ? 16 : 8;
        const double whole = double(s.width) * s.height * s.channels * type_size(s.original_type) +
                             double(s.width + 1) * (s.height + 1) * s.channels * words;
        if (!streams(opt.streaming, whole, opt.read.max_memory)) return std::nullopt;
    }
    Stopwatch total;
    const auto plan = plan_streamed_sat(input, opt.read, opt.sat, output);
    if (!plan) {
        if (opt.streaming == Streaming::on)
            throw UsageError(input + ": this table does not stream: the in-memory build repairs or refuses non-finite "
                                     "values, refuses float sums that overflow their storage, and an order 2 or 3 "
                                     "table of float storage or too narrow an exact word; the in-memory build says which");
        return std::nullopt;
    }
    require_memory(input, double(plan->working_bytes), opt.read.max_memory, "streaming");
    ImageSpec stamp;
    stamp_build_key(stamp, opt.build_key, output);
    Stopwatch sw;
    write_streamed_sat(input, opt.read, *plan, output, stamp.metadata);
    const double t_build = sw.seconds();
    Json r;
    r["input"] = {{"path", input}, {"width", plan->width}, {"height", plan->height}, {"channels", plan->channels},
                  {"type", to_string(plan->input)}, {"channel_names", plan->channel_names}};
    r["output"] = output;
    r["storage"] = to_string(plan->storage);
    r["storage_note"] = plan->note;
    r["order"] = plan->order;
    r["values"] = plan->texture ? "texture" : "stored";
    if (plan->texture) r["source_colorspace"] = to_string(plan->source);
    r["repaired_nonfinite"] = 0;
    r["table_mib"] = double(plan->table_bytes) / 1048576.0;
    r["table_nonfinite_entries"] = 0;
    r["unit"] = plan->unit;
    r["offset"] = plan->offset.empty() ? std::vector<double>(std::size_t(plan->channels), 0.0) : plan->offset;
    r["bounds"] = {{"entry_error", plan->entry_error},
                   {"max_exact_area", plan->max_exact_area},
                   {"meaning", kBoundsMeaning}};
    if (opt.measure) r["error"] = "not measured: the table was streamed (the check needs the whole table)";
    r["seconds"] = {{"read", 0.0}, {"build", t_build}, {"write", 0.0}, {"total", total.seconds()}};
    r["build_gpix_per_s"] = double(plan->width) * plan->height / std::max(t_build, 1e-9) / 1e9;
    r["streamed"] = true;
    r["working_set_bytes"] = plan->working_bytes;
    r["peak_mib"] = peak_memory_mib();
    JobResult res{std::move(r), {}};
    if (plan->widened) res.warn(WarningKind::overflow, plan->note);
    if (plan->wraps) res.warn(WarningKind::wrap, plan->note);
    return res;
}

}  // namespace

JobResult run_mksat(const std::string& input, const std::string& output, const MakeSatOptions& opt) {
    refuse_overwriting_input({input}, output);
    if (output != "-" && file_extension(output) != "exr")
        throw UsageError(output + ": summed-area tables are written as OpenEXR (.exr)");
    if (auto streamed = run_streamed(input, output, opt)) return std::move(*streamed);
    Stopwatch total;
    Stopwatch sw;
    const Image img = opt.color && opt.sat.texture_values ? linear_texture(input, opt) : read_image(input, opt.read);
    const double t_read = sw.seconds();
    sw.reset();
    const Sat sat = detail::naming_file(input, [&] { return build_sat(img, opt.sat); });
    const double t_build = sw.seconds();
    sw.reset();
    ImageSpec stamp;
    stamp_build_key(stamp, opt.build_key, output);
    write_sat(output, sat, stamp.metadata);
    const double t_write = sw.seconds();

    Json r;
    r["input"] = {{"path", input}, {"width", img.width()}, {"height", img.height()}, {"channels", img.channels()},
                  {"type", to_string(img.storage())}, {"channel_names", img.spec().channel_names}};
    r["output"] = output;
    r["storage"] = to_string(sat.storage());
    r["storage_note"] = sat.note();
    r["order"] = sat.order();
    r["values"] = sat.texture_values() ? "texture" : "stored";
    if (sat.texture_values()) r["source_colorspace"] = to_string(sat.source_colorspace());
    r["repaired_nonfinite"] = sat.repaired();
    r["table_mib"] = double(sat.table_bytes()) / 1048576.0;
    r["table_nonfinite_entries"] = sat.nonfinite_entries();
    r["unit"] = sat.unit();
    Json offsets = Json::array(), bounds = Json::array();
    for (int c = 0; c < sat.channels(); ++c) {
        offsets.push_back(sat.offset(c));
        bounds.push_back(sat.entry_error(c));
    }
    r["offset"] = offsets;
    r["bounds"] = {{"entry_error", bounds},
                   {"max_exact_area", sat.max_exact_area()},
                   {"meaning", kBoundsMeaning}};
    Json sec = {{"read", t_read}, {"build", t_build}, {"write", t_write}};
    r["build_gpix_per_s"] = double(img.width()) * img.height() / std::max(t_build, 1e-9) / 1e9;
    if (opt.measure) {
        sw.reset();
        // The reference sums what the table summed: texture values, the repaired pixels.
        const Image values = opt.sat.texture_values ? texture_values(img) : Image();
        const Image& summed = opt.sat.texture_values ? values : img;
        std::size_t n = 0;
        r["error"] = sat.repaired() > 0 ? measure_sat(sat, repair_nonfinite(summed, opt.sat.fix_nan, n), opt.check)
                                        : measure_sat(sat, summed, opt.check);
        sec["measure"] = sw.seconds();
    }
    sec["total"] = total.seconds();
    r["seconds"] = sec;
    r["streamed"] = false;
    r["working_set_bytes"] = double(img.bytes()) + double(sat.table_bytes());
    r["peak_mib"] = peak_memory_mib();
    JobResult res{std::move(r), {}};
    if (sat.widened()) res.warn(WarningKind::overflow, sat.note());
    if (sat.boxes_wrap()) res.warn(WarningKind::wrap, sat.note());
    if (sat.repaired() > 0) res.warn(WarningKind::nonfinite, fmt::format("repaired {} non-finite values", sat.repaired()));
    return res;
}

}  // namespace parvo
