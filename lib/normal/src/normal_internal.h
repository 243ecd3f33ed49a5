// The fused 3×3 height → normal row kernel (normal.cpp), compiled for AVX-512, AVX2 and
// baseline x86-64 in normal_kernels.cpp. Every path runs the same IEEE operations in the same
// order as normal.cpp's generic loops (no FMA), so outputs have the same bits on every machine.
#pragma once

namespace parvo::detail {

struct NormalRow3 {
    float s0, s1, s2, d0, d1, d2;  // smoothing and derivative taps
    float st, vsign, off, mul;     // strength, v sign, encoding offset and scale
    int lo, hi;                    // wrapped column of x = -1 and x = w (-1: black, zero)
    int nc;                        // 3 (xyz) or 2 (xy) interleaved output floats per texel
};

// One row of normals from height rows a, b, c (y - 1, y, y + 1) into p; vs and vd are scratch
// rows of w + 2 floats. Returns false, with p unspecified, when the slopes are too large for
// the plain normalization (the caller then takes the scaled path).
bool normal_row3(const NormalRow3& k, const float* a, const float* b, const float* c, int w, float* vs, float* vd,
                 float* p);

}  // namespace parvo::detail
