// The mksat job: read, build, write, report.
#include <parvo/detail/naming.h>

#include <parvo/mksat.h>

#include <parvo/build_key.h>
#include <parvo/error.h>

#include <cmath>

#include <fmt/format.h>

namespace parvo {

namespace {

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

}  // namespace

JobResult run_mksat(const std::string& input, const std::string& output, const MakeSatOptions& opt) {
    refuse_overwriting_input({input}, output);
    if (output != "-" && file_extension(output) != "exr")
        throw UsageError(output + ": summed-area tables are written as OpenEXR (.exr)");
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
                   {"meaning", "entry_error: largest error of any table entry (value units); an integer box sum is off "
                               "by at most 4x that. max_exact_area: texels a box may cover and stay exact (exact "
                               "storage; 0 for float)"}};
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
    r["peak_mib"] = peak_memory_mib();
    JobResult res{std::move(r), {}};
    if (sat.widened()) res.warn(WarningKind::overflow, sat.note());
    if (sat.boxes_wrap()) res.warn(WarningKind::wrap, sat.note());
    if (sat.repaired() > 0) res.warn(WarningKind::nonfinite, fmt::format("repaired {} non-finite values", sat.repaired()));
    return res;
}

}  // namespace parvo
