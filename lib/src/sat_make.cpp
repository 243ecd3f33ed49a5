// The mksat job: read, build, write, report.
#include <parvo/mksat.h>

#include <parvo/error.h>

#include <cmath>

namespace parvo {

Json make_sat(const std::string& input, const std::string& output, const MakeSatOptions& opt) {
    refuse_overwriting_input({input}, output);
    if (output != "-" && file_extension(output) != "exr")
        throw UsageError(output + ": summed-area tables are written as OpenEXR (.exr)");
    Stopwatch total;
    Stopwatch sw;
    const Image img = read_image(input, opt.read);
    const double t_read = sw.seconds();
    sw.reset();
    const Sat sat = build_sat(img, opt.sat);
    const double t_build = sw.seconds();
    sw.reset();
    write_sat(output, sat);
    const double t_write = sw.seconds();

    Json r;
    r["input"] = {{"path", input}, {"width", img.width()}, {"height", img.height()}, {"channels", img.channels()},
                  {"type", to_string(img.storage())}, {"channel_names", img.spec().channel_names}};
    r["output"] = output;
    r["storage"] = to_string(sat.storage());
    r["storage_note"] = sat.note();
    r["order"] = sat.order();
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
        std::size_t n = 0;  // the reference sums what the table summed: the repaired pixels
        r["error"] = sat.repaired() > 0 ? measure_sat(sat, repair_nonfinite(img, opt.sat.fix_nan, n), opt.check)
                                        : measure_sat(sat, img, opt.check);
        sec["measure"] = sw.seconds();
    }
    sec["total"] = total.seconds();
    r["seconds"] = sec;
    r["peak_mib"] = peak_memory_mib();
    return r;
}

}  // namespace parvo
