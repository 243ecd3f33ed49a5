// parvo/json.h — where JSON enters parvo (layer: scene): the Json type, and the JSON form of
// the results of the layers below, which never see JSON themselves.
//
//   parvo::Json j = parvo::to_json(parvo::compare(a, b));   // {"rmse", "max_abs", ...}
//   j["methods"] = parvo::to_json(comparison)["methods"];
//
// Pitfall: JSON has no infinity: an infinite PSNR (identical images) is written as null.
#pragma once
#include <parvo/bake.h>
#include <parvo/compare.h>
#include <parvo/metrics.h>

#include <nlohmann/json.hpp>

namespace parvo {

using Json = nlohmann::ordered_json;  // keys keep their insertion order in reports

Json to_json(const ErrorStats& e);   // rmse, max_abs, mean_abs, psnr_db, samples, nonfinite
Json to_json(const BakeReport& r);   // octaves, footprints, samples, seconds, error_vs_reference
Json to_json(const Comparison& c);   // threads, judged_pixels, reference{...}, methods[...]

}  // namespace parvo
