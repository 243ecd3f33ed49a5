// Lat-long environment maps in OpenEXR: maketx's border-sampled edges (oiio:sampleborder), which
// TextureSystem expects there. (The rows' solid-angle weights are the pyramid's: solid_angle_rows.)
#include <parvo/mkmip.h>

#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>

namespace parvo {

void latlong_border(Image& lv) {
    // The first and last rows sit on the poles: one value each; the first and last columns on
    // the same meridian: their mean (maketx's fix_latl_edges).
    const int w = lv.width(), h = lv.height(), nc = lv.channels();
    std::vector<float> row(std::size_t(w) * nc);
    for (int y : {0, h - 1}) {
        lv.get_row(y, row.data());
        std::vector<double> sum(std::size_t(nc), 0.0);
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) sum[c] += row[std::size_t(x) * nc + c];
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) row[std::size_t(x) * nc + c] = float(sum[c] / w);
        lv.set_row(y, row.data());
    }
    tbb::parallel_for(0, h, [&](int y) {  // the two texels of each row, not the whole row
        for (int c = 0; c < nc; ++c) {
            const float m = 0.5f * lv.get(0, y, c) + 0.5f * lv.get(w - 1, y, c);
            lv.set(0, y, c, m), lv.set(w - 1, y, c, m);
        }
    });
}

}  // namespace parvo
