// mknormal streamed (mknormal.h, MakeNormalOptions::streaming): heights from a RowReader through
// a window of rows, normals a band at a time into a RowWriter. The in-memory job's bytes.
#include "mknormal_stream.h"

#include <parvo/build_key.h>
#include <parvo/normal_stream.h>
#include <parvo/report.h>
#include <parvo/stream.h>

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <cstring>
#include <vector>

namespace parvo::detail {

namespace {

constexpr int kBand = 64;  // output rows a band: enough for both threads, few rows held

// Height rows [lo, hi) in a ring, with the first and last `r` rows of the image kept apart
// (the kernel's wrapped taps at the top and bottom edges reach them).
class Window {
public:
    Window(int w, int h, int r) : w_(w), h_(h), r_(r), cap_(kBand + 2 * r + 1), ring_(std::size_t(w) * cap_),
                                  top_(std::size_t(w) * std::min(r, h)), bottom_(std::size_t(w) * r) {}
    const float* operator()(int yy) const {
        if (yy >= lo_ && yy < hi_) return ring_.data() + std::size_t(yy % cap_) * w_;
        if (yy < r_) return top_.data() + std::size_t(yy) * w_;
        if (yy >= h_ - r_ && have_bottom_) return bottom_.data() + std::size_t(yy - (h_ - r_)) * w_;
        throw std::logic_error(fmt::format("height row {} is outside the window [{}, {})", yy, lo_, hi_));
    }
    // Row hi_ appended (dropping rows below hi_ - cap_).
    void push(const float* row) {
        std::memcpy(ring_.data() + std::size_t(hi_ % cap_) * w_, row, std::size_t(w_) * 4);
        if (hi_ < r_) std::memcpy(top_.data() + std::size_t(hi_) * w_, row, std::size_t(w_) * 4);
        ++hi_;
        lo_ = std::max(lo_, hi_ - cap_);
    }
    void set_bottom(int yy, const float* row) {
        std::memcpy(bottom_.data() + std::size_t(yy - (h_ - r_)) * w_, row, std::size_t(w_) * 4);
        have_bottom_ = true;
    }
    int rows() const { return hi_; }
    std::size_t bytes() const { return (ring_.size() + top_.size() + bottom_.size()) * 4; }

private:
    int w_, h_, r_, cap_, lo_ = 0, hi_ = 0;
    std::vector<float> ring_, top_, bottom_;
    bool have_bottom_ = false;
};

// The next n rows of `in` as heights (height_plane of the rows as read).
std::vector<float> read_heights(RowReader& in, int n, HeightChannel c) {
    ImageSpec s = in.spec();
    s.height = n;
    Image band(s, in.storage(), Uninitialized{});
    in.read(n, band.raw());
    return height_plane(band, c);
}

// Periodic vertical wrap: the last r rows first, from a second pass over the file.
void read_bottom(const std::string& input, const ReadOptions& ro, HeightChannel c, int r, Window& win) {
    auto in = RowReader::open(input, ro);
    const int w = in->spec().width, h = in->spec().height;
    while (in->next_row() < h) {
        const int y0 = in->next_row(), n = std::min(kBand, h - y0);
        const std::vector<float> hs = read_heights(*in, n, c);
        for (int i = 0; i < n; ++i)
            if (y0 + i >= h - r) win.set_bottom(y0 + i, hs.data() + std::size_t(i) * w);
    }
}

}  // namespace

std::size_t streamed_normal_bytes(const RowReader& in, const NormalPlan& plan, std::size_t writer) {
    const double w = in.spec().width;
    const double window = w * (kBand + 4.0 * plan.radius + 1) * 4;
    const double bands = w * kBand * (double(in.row_bytes()) / w + 4 + plan.spec.channels * (type_size(plan.type) + 4.0));
    return std::size_t(window + bands + double(in.working_bytes()) + double(writer));
}

void write_normals_streamed(const std::string& input, const MakeNormalOptions& o, RowReader& in,
                            const NormalPlan& plan, RowWriter& out) {
    const int w = in.spec().width, h = in.spec().height, r = plan.radius;
    Window win(w, h, r);
    ReadOptions ro = o.read;
    ro.colorspace = ColorSpace::raw;
    if (plan.wrap.t == WrapMode::periodic) read_bottom(input, ro, o.normal.channel, r, win);  // a pipe: its spool
    NonfiniteHeights bad;
    ImageSpec bs = plan.spec;
    bs.height = std::min(kBand, h);
    Image band(bs, plan.type, Uninitialized{});
    for (int y0 = 0; y0 < h; y0 += kBand) {
        const int y1 = std::min(h, y0 + kBand), need = std::min(h, y1 + r);
        while (win.rows() < need) {
            const int first = win.rows(), n = std::min(kBand, need - first);
            const std::vector<float> hs = read_heights(in, n, o.normal.channel);
            bad.add(count_nonfinite_heights(hs.data(), w, n, first));
            for (int i = 0; i < n; ++i) win.push(hs.data() + std::size_t(i) * w);
        }
        if (bad.count) continue;  // counted to the end for the error's total; nothing written
        height_to_normal_rows(std::cref(win), w, h, y0, y1, o.normal, plan.wrap, band);
        out.write(y1 - y0, band.raw());
    }
    try {
        bad.check();
    } catch (const Error& e) {
        throw Error(input, e);
    }
    out.close();
}

}  // namespace parvo::detail
