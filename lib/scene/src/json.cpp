// JSON for the results of the layers below scene (json.h).
#include <parvo/json.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parvo {

Json to_json(const ErrorStats& e) {
    Json j;
    j["rmse"] = e.rmse;
    j["max_abs"] = e.max_abs;
    j["mean_abs"] = e.mean_abs;
    if (std::isfinite(e.psnr)) j["psnr_db"] = e.psnr;
    else j["psnr_db"] = nullptr;  // identical: JSON has no infinity
    j["samples"] = e.samples;
    j["nonfinite"] = e.nonfinite;
    return j;
}

Json to_json(const BakeReport& r) {
    Json j;
    if (r.bands.requested > 0) j["octaves_requested"] = r.bands.requested;
    else j["octaves_requested"] = "auto";
    j["octaves_used"] = r.octaves_max;
    j["octaves_used_min"] = r.octaves_min;
    j["octaves_below_nyquist"] = r.bands.below_nyquist;
    j["last_octave_weight"] = r.bands.last_weight;
    j["stripe_weight"] = r.bands.stripe_weight;
    j["footprint_min"] = r.footprint_min;
    j["footprint_max"] = r.footprint_max;
    j["samples"] = r.samples;
    j["seconds"] = r.seconds;
    j["samples_per_s"] = r.samples_per_s;
    j["coverage"] = r.coverage;
    j["error_vs_reference"] = parvo::to_json(r.error);
    return j;
}

Json to_json(const Comparison& c) {
    Json j;
    j["threads"] = c.threads;
    j["judged_pixels"] = c.judged_pixels;
    double smallest = std::numeric_limits<double>::infinity();
    for (const MethodResult& m : c.methods) smallest = std::min(smallest, m.error.rmse);
    j["reference"] = {{"samples_per_pixel", c.reference_samples},
                      {"change_when_samples_doubled_rmse", c.reference_change},
                      {"smallest_method_rmse", std::isfinite(smallest) ? Json(smallest) : Json(nullptr)},
                      {"converged", c.converged},
                      {"flicker", c.reference_flicker}};
    j["methods"] = Json::array();
    for (const MethodResult& m : c.methods) {
        Json e = parvo::to_json(m.error);
        j["methods"].push_back({{"method", m.name.empty() ? std::string(to_string(m.method)) : m.name},
                                {"render_s", m.render_s},
                                {"lookup_s", m.lookup_s},
                                {"lookups", m.lookups},
                                {"lookups_per_s", m.lookups_per_s},
                                {"rmse", e["rmse"]},
                                {"psnr_db", e["psnr_db"]},
                                {"max_abs", e["max_abs"]},
                                {"mean_abs", e["mean_abs"]},
                                {"popping", m.popping},
                                {"flicker", m.flicker}});
        if (sat_order(m.method))
            j["methods"].back().update({{"table_build_s", m.table_s}, {"table_mib", double(m.table_bytes) / 1048576.0}});
    }
    return j;
}

}  // namespace parvo
