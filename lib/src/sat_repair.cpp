// fix_nan for summed-area tables: non-finite texels replaced before summing.
#include <parvo/sat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace parvo {

Image repair_nonfinite(const Image& img, FixNan mode, std::size_t& count) {
    Image out = img;
    const int w = img.width(), h = img.height(), c = img.channels();
    std::vector<double> rows[3], fixed(std::size_t(w) * c);
    for (auto& r : rows) r.resize(std::size_t(w) * c);
    auto load = [&](int y, std::vector<double>& r) { img.get_row(std::clamp(y, 0, h - 1), r.data()); };
    load(-1, rows[0]);
    load(0, rows[1]);
    count = 0;
    for (int y = 0; y < h; ++y) {
        load(y + 1, rows[2]);
        bool any = false;
        for (std::size_t i = 0; i < fixed.size(); ++i) {
            double v = rows[1][i];
            if (!std::isfinite(v)) {
                any = true;
                ++count;
                double s = 0;
                int n = 0;
                if (mode == FixNan::box3) {
                    const int x = int(i / c), ch = int(i % c);
                    for (int dy = 0; dy < 3; ++dy) {
                        if ((dy == 0 && y == 0) || (dy == 2 && y == h - 1)) continue;
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int xx = x + dx;
                            if (xx < 0 || xx >= w) continue;
                            const double u = rows[dy][std::size_t(xx) * c + ch];
                            if (std::isfinite(u)) s += u, ++n;
                        }
                    }
                }
                v = n ? s / n : 0.0;
            }
            fixed[i] = v;
        }
        if (any) {
            std::vector<float> f(fixed.begin(), fixed.end());
            if (img.storage() == DataType::float64) {
                std::memcpy(out.row<double>(y), fixed.data(), fixed.size() * sizeof(double));
            } else {
                out.set_row(y, f.data());
            }
        }
        std::swap(rows[0], rows[1]);
        std::swap(rows[1], rows[2]);
    }
    return out;
}

}  // namespace parvo
