// What mkmip's sources share inside jobs (mkmip.cpp, mkmip_shape.cpp, mkmip_latlong.cpp).
#pragma once
#include <parvo/image.h>

#include <vector>

namespace parvo {

// Lat-long rows: the mean of sin(pi t) over each row's band of a level of height h.
std::vector<double> latlong_row_weights(int h);
Image latlong_weighted(const Image& src);  // float, every row times its weight
void latlong_unweight(Image& level);       // float level: every row over its weight
void latlong_unweight(std::vector<double>& ref, int w, int h, int channels);
// maketx's border-sampled lat-long edges: pole rows one value each, first and last columns equal.
void latlong_border(Image& level);

}  // namespace parvo
