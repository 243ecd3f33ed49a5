// Shared by texture.cpp and sample.cpp: texel indices from unbounded coordinates, and the
// summed-area tables of the sat methods.
#pragma once
#include <parvo/filter.h>
#include <parvo/sat.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

namespace parvo::detail {

// Integer-valued coordinate i (any magnitude) -> texel index in [0, n), -1 for black. Reduced
// in floating point first so a huge coordinate never overflows the int conversion.
struct SatTable {
    std::vector<Sat> sats;
    int src[4] = {-1, -1, -1, -1};
    float value[4] = {0, 0, 0, 0};
    double seconds = 0;
    template <class Query> void lookup(Query&& q, float out[4]) const {
        double avg[4];
        int at = 0;
        for (const Sat& s : sats) q(s, avg + at), at += s.channels();
        for (int k = 0; k < 4; ++k) out[k] = src[k] >= 0 ? float(avg[src[k]]) : value[k];
    }
};

struct SatCache {
    std::mutex m;
    std::unique_ptr<SatTable> order[2];  // box, tent
    Sat file;                            // Texture::use_sat's table (empty: build them)
    std::string name;
};

}  // namespace parvo::detail
