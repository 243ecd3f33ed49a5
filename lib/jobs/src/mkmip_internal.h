// What mkmip's sources share inside jobs (mkmip.cpp, mkmip_shape.cpp, mkmip_latlong.cpp).
#pragma once
#include <parvo/image.h>

#include <vector>

namespace parvo {

// maketx's border-sampled lat-long edges: pole rows one value each, first and last columns equal.
void latlong_border(Image& level);

}  // namespace parvo
