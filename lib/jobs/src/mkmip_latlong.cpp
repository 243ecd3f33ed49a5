// Lat-long environment maps: rows weighted by the solid angle they cover, so the poles, whose
// texels cover almost nothing, do not count as much as the equator in coarse levels; and for
// OpenEXR, maketx's border-sampled edges (oiio:sampleborder), which TextureSystem expects there.
#include <parvo/mkmip.h>

#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>

namespace parvo {

std::vector<double> latlong_row_weights(int h) {
    // The mean of sin(pi t) over row j's band [j/h, (j+1)/h]: these cascade exactly (a band's
    // weight is the mean of its halves'), so a box pyramid of weighted rows is exact.
    std::vector<double> w(static_cast<std::size_t>(h));
    for (int j = 0; j < h; ++j)
        w[std::size_t(j)] = h / std::numbers::pi * (std::cos(std::numbers::pi * j / h) - std::cos(std::numbers::pi * (j + 1) / h));
    return w;
}

namespace {

// Every row of `img` (float) times (or, with divide, over) its weight.
void scale_rows(Image& img, bool divide) {
    const auto w = latlong_row_weights(img.height());
    const std::size_t n = std::size_t(img.width()) * img.channels();
    tbb::parallel_for(0, img.height(), [&](int y) {
        float* row = img.row<float>(y);
        const double k = divide ? 1.0 / w[std::size_t(y)] : w[std::size_t(y)];
        for (std::size_t i = 0; i < n; ++i) row[i] = float(row[i] * k);
    });
}

}  // namespace

Image latlong_weighted(const Image& src) {
    Image f(src.spec(), DataType::float32, Uninitialized{});  // converted and weighted in one pass
    const auto w = latlong_row_weights(src.height());
    const std::size_t n = std::size_t(src.width()) * src.channels();
    tbb::parallel_for(0, src.height(), [&](int y) {
        float* row = f.row<float>(y);
        src.get_row(y, row);
        const double k = w[std::size_t(y)];
        for (std::size_t i = 0; i < n; ++i) row[i] = float(row[i] * k);
    });
    return f;
}

void latlong_unweight(Image& level) { scale_rows(level, true); }

void latlong_unweight(std::vector<double>& ref, int w, int h, int channels) {
    const auto wt = latlong_row_weights(h);
    const std::size_t n = std::size_t(w) * channels;
    for (int y = 0; y < h; ++y)
        for (std::size_t i = 0; i < n; ++i) ref[std::size_t(y) * n + i] /= wt[std::size_t(y)];
}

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
    for (int y = 0; y < h; ++y) {
        lv.get_row(y, row.data());
        for (int c = 0; c < nc; ++c) {
            const float m = 0.5f * row[std::size_t(c)] + 0.5f * row[std::size_t(w - 1) * nc + c];
            row[std::size_t(c)] = row[std::size_t(w - 1) * nc + c] = m;
        }
        lv.set_row(y, row.data());
    }
}

}  // namespace parvo
