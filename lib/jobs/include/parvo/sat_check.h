// parvo/sat_check.h — brute-force references for summed-area queries, and the error report. (layer: jobs)
//
// Each reference integrates the box-reconstructed texture directly (texel (i,j) covers
// [i,i+1)x[j,j+1)), in long double, over every texel the footprint touches:
//   double r = parvo::reference_box_average(img, 1.5, 2.25, 9.0, 4.0, /*c=*/0, wrap);
//   parvo::Json e = parvo::measure_sat(table, img);   // random boxes, quads, B-splines
//
// Values are in Image::get_row units (uint8 code / 255, ...), wrap as in sat.h. Cost is the
// footprint's area (quads: area times 4 clips), so keep footprints small outside of tests.
#pragma once
#include <parvo/report.h>
#include <parvo/sat.h>

#include <array>
#include <cstdint>

namespace parvo {

double reference_texel(const Image& img, long x, long y, int c, Wrap wrap);  // 0 beyond black edges
long long reference_box_codes(const Image& img, long x0, long y0, long x1, long y1, int c);  // integer input
double reference_box_sum(const Image& img, long x0, long y0, long x1, long y1, int c, Wrap wrap);
double reference_box_average(const Image& img, double x0, double y0, double x1, double y1, int c, Wrap wrap);
double reference_quad_average(const Image& img, const std::array<Vec2, 4>& q, int c, Wrap wrap);
double reference_bspline(const Image& img, int m, Vec2 centre, Vec2 width, int c, Wrap wrap);

struct SatCheckOptions {
    int boxes = 200;         // random boxes per size (1x1, 8x8, 64x64, random); plus the full image
    int footprints = 100;    // fractional boxes, quads and (order >= 2) B-splines
    std::uint32_t seed = 1;
};

// Measured error of `sat` (built from `source`) against the references: per kind of query the
// count, max |error| and max stated bound (value units), and whether every error was within
// its bound. Integer boxes of exact tables are compared in integer codes.
Json measure_sat(const Sat& sat, const Image& source, const SatCheckOptions& opt = {});

}  // namespace parvo
