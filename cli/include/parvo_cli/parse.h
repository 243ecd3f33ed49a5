// parvo_cli/parse.h — option values that are lists: numbers, x,y,z vectors, WxH sizes.
//
//   Vec3 eye = parvo::cli::parse_vec3("--eye", "0,1.5,-2");
//   auto r = parvo::cli::parse_numbers("--region", "0,0,1,1", 4, 4);
//   auto d = parvo::cli::parse_dims("--resolution", "512x256", 3, 1, 1 << 20);   // {512, 256}
//
// Every item must be a whole finite number (no trailing text, no NaN or inf); a bad item or a
// wrong count is a UsageError quoting the option and the text.
#pragma once
#include <parvo/vec.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo::cli {

// lo..hi comma-separated finite numbers.
std::vector<double> parse_numbers(const std::string& what, const std::string& text, std::size_t lo, std::size_t hi);
// Exactly three: x,y,z.
Vec3 parse_vec3(const std::string& what, const std::string& text);
// 1..max_dims integers in [lo, hi] separated by 'x' ("512", "512x256", "64x64x32").
std::vector<int> parse_dims(const std::string& what, const std::string& text, std::size_t max_dims, int lo, int hi);

}  // namespace parvo::cli
