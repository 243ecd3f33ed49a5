// Close matches for an unknown colour space name (layer: ocio, private).
#pragma once
#include <string>
#include <vector>

namespace parvo::detail {

// "; close: 'ACEScg', 'ACES2065-1'" (the few names nearest by edit distance, ignoring case and
// punctuation), or "; known: ..." listing all when none is close.
std::string close_matches(const std::string& name, const std::vector<std::string>& known);

}  // namespace parvo::detail
