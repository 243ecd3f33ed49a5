// maketx's rewrites of the source before the pyramid (constant, opaque and monochrome detection,
// channel count and names) and the hints it records (average and constant colour, fingerprint).
#include <parvo/mkmip.h>

#include "mkmip_internal.h"

#include <parvo/stopwatch.h>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace parvo {

namespace {

// Per-channel min, max and sum of the values as stored (no colour decoding: maketx's stats).
struct Stats {
    std::vector<double> min, max, sum;
    std::vector<std::size_t> finite;
    bool monochrome = true;  // channels 0, 1 and 2 equal in every pixel
    explicit Stats(int n = 0)
        : min(std::size_t(n), std::numeric_limits<double>::infinity()),
          max(std::size_t(n), -std::numeric_limits<double>::infinity()), sum(std::size_t(n), 0.0),
          finite(std::size_t(n), 0) {}
    void join(const Stats& o) {
        for (std::size_t c = 0; c < min.size(); ++c)
            min[c] = std::min(min[c], o.min[c]), max[c] = std::max(max[c], o.max[c]), sum[c] += o.sum[c],
            finite[c] += o.finite[c];
        monochrome = monochrome && o.monochrome;
    }
    std::vector<double> mean() const {  // of the finite values; 0 for a channel without one
        std::vector<double> m(sum.size(), 0.0);
        for (std::size_t c = 0; c < m.size(); ++c) m[c] = finite[c] ? sum[c] / double(finite[c]) : 0.0;
        return m;
    }
};

// One row's min, max, sum and count of the finite values (as OIIO's computePixelStats) of NC
// channels `stride` floats apart: NC independent chains, each summed in x order (in double) as
// one channel at a time would be, so the results do not depend on NC.
template <int NC>
void row_stats(const float* row, int w, int stride, float* lo_out, float* hi_out, double* sum_out, std::size_t* n_out) {
    float lo[NC], hi[NC];
    double sum[NC];
    std::size_t n[NC];
    for (int c = 0; c < NC; ++c) lo[c] = std::numeric_limits<float>::infinity(), hi[c] = -lo[c], sum[c] = 0, n[c] = 0;
    for (int x = 0; x < w; ++x) {
        const float* p = row + std::size_t(x) * stride;
        for (int c = 0; c < NC; ++c) {
            const float v = p[c];
            const bool f = std::isfinite(v);
            lo[c] = f && v < lo[c] ? v : lo[c], hi[c] = f && v > hi[c] ? v : hi[c];
            sum[c] += f ? v : 0.0f, n[c] += f;
        }
    }
    for (int c = 0; c < NC; ++c) lo_out[c] = lo[c], hi_out[c] = hi[c], sum_out[c] = sum[c], n_out[c] = n[c];
}

Stats pixel_stats(const Image& img) {
    const int nc = img.channels(), w = img.width();
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, img.height(), 16), Stats(nc),
        [&](const tbb::blocked_range<int>& r, Stats s) {
            std::vector<float> row(std::size_t(w) * nc);
            const std::size_t k = static_cast<std::size_t>(nc);
            std::vector<float> lo(k), hi(k);
            std::vector<double> sum(k);
            std::vector<std::size_t> n(k);
            for (int y = r.begin(); y < r.end(); ++y) {
                img.get_row(y, row.data());
                for (int c = 0; c < nc; c += 4) {  // 4 channels' chains in flight (bump slopes: 4 + 2)
                    const auto at = std::size_t(c);
                    float *l = &lo[at], *u = &hi[at];
                    if (nc - c >= 4) row_stats<4>(row.data() + c, w, nc, l, u, &sum[at], &n[at]);
                    else if (nc - c == 3) row_stats<3>(row.data() + c, w, nc, l, u, &sum[at], &n[at]);
                    else if (nc - c == 2) row_stats<2>(row.data() + c, w, nc, l, u, &sum[at], &n[at]);
                    else row_stats<1>(row.data() + c, w, nc, l, u, &sum[at], &n[at]);
                }
                for (int c = 0; c < nc; ++c) {
                    s.min[c] = std::min(s.min[c], double(lo[c])), s.max[c] = std::max(s.max[c], double(hi[c]));
                    s.sum[c] += sum[c], s.finite[c] += n[c];
                }
                if (nc >= 3 && s.monochrome) {
                    bool same = true;
                    for (int x = 0; x < w; ++x) {
                        const float* p = &row[std::size_t(x) * nc];
                        same &= (p[0] == p[1]) & (p[1] == p[2]);
                    }
                    s.monochrome = same;
                }
            }
            return s;
        },
        [](Stats a, const Stats& b) { a.join(b); return a; });
}

std::string join(const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += fmt::format("{}{:g}", s.empty() ? "" : ",", float(x));
    return s;
}

// The first n channels of img, new ones 0; the alpha kept where it still is one. The samples
// are copied as stored, rows in parallel: a 4096² RGBA half source lost its alpha in 0.2 s serial.
Image first_channels(const Image& img, int n) {
    ImageSpec spec = img.spec();
    spec.channels = n;
    spec.channel_names = default_channel_names(n);
    for (int c = 0; c < std::min(n, img.channels()); ++c) spec.channel_names[c] = img.spec().channel_names[c];
    if (spec.alpha_channel >= n) spec.alpha_channel = -1;
    Image out(spec, img.storage(), Uninitialized{});
    const int inc = img.channels(), kept = std::min(n, inc);
    auto copy = [&]<class T>(T) {  // samples as same-sized words: no memcpy call per pixel
        tbb::parallel_for(0, img.height(), [&](int y) {
            const T* in = img.row<T>(y);
            T* o = out.row<T>(y);
            for (int x = 0; x < img.width(); ++x, in += inc, o += n) {
                for (int c = 0; c < kept; ++c) o[c] = in[c];
                for (int c = kept; c < n; ++c) o[c] = T(0);
            }
        });
    };
    switch (type_size(img.storage())) {
        case 1: copy(uint8_t()); break;
        case 2: copy(uint16_t()); break;
        case 4: copy(uint32_t()); break;
        default: copy(uint64_t());
    }
    return out;
}

bool whole_window(const ImageSpec& s) {
    return (s.data_window.width == 0 || (s.data_window.x == 0 && s.data_window.y == 0)) &&
           (s.display_window.width == 0 || s.display_window == s.data_window || s.data_window.width == 0);
}

bool is_alpha_name(const std::string& n) {
    auto ends = [&](const char* t) {
        const std::size_t k = std::char_traits<char>::length(t);
        return n.size() >= k && std::equal(n.end() - long(k), n.end(), t, [](char a, char b) {
                   return std::tolower(static_cast<unsigned char>(a)) == b;
               });
    };
    return n == "A" || n == "a" || ends(".a") || ends("alpha");
}

// maketx's order: constant, then opaque or monochrome, then the channel count and names.
Json shape_source(Image& src, const ShapeOptions& o, int tile_w, int tile_h, std::vector<double>& average,
                  std::vector<double>& constant) {
    const Stats st = pixel_stats(src);
    const int nc = src.channels();
    average = st.mean();
    Json j = {{"constant", false}, {"opaque", false}, {"monochrome", false}};
    constant.clear();
    if (st.min == st.max && whole_window(src.spec())) {
        constant = st.min;
        j["constant"] = true;
        if (o.constant && (src.width() > tile_w || src.height() > tile_h)) {
            ImageSpec spec = src.spec();
            spec.width = std::min(tile_w, src.width()), spec.height = std::min(tile_h, src.height());
            spec.data_window = spec.display_window = Window{};
            Image small(spec, src.storage());
            std::vector<float> row(std::size_t(spec.width) * nc);
            for (int x = 0; x < spec.width; ++x)
                for (int c = 0; c < nc; ++c) row[std::size_t(x) * nc + c] = float(constant[c]);
            for (int y = 0; y < spec.height; ++y) small.set_row(y, row.data());
            src = std::move(small);
        }
    }
    const int a = src.spec().alpha_channel;
    int keep = o.channels > 0 ? o.channels : nc;
    if (o.opaque && o.channels <= 0 && a == nc - 1 && st.min[a] == 1 && st.max[a] == 1) {
        keep = nc - 1, j["opaque"] = true;
    } else if (o.monochrome && o.channels <= 0 && nc == 3 && a < 0 && st.monochrome) {
        keep = 1, j["monochrome"] = true;
    }
    if (keep != nc) {
        src = first_channels(src, keep);
        if (keep == 1 && o.channels <= 0) src.spec().channel_names = default_channel_names(1);
    }
    average.resize(std::size_t(keep), 0.0);
    if (!constant.empty()) constant.resize(std::size_t(keep), 0.0);
    for (int c = 0; c < std::min(int(o.names.size()), src.channels()); ++c) {
        if (o.names[c].empty()) continue;
        src.spec().channel_names[c] = o.names[c];
        if (is_alpha_name(o.names[c])) src.spec().alpha_channel = c;
    }
    j["channels"] = src.channels();
    j["channel_names"] = src.spec().channel_names;
    return j;
}

// What maketx hashes after the pixels: the filter's name and a space, then its other words.
std::string fingerprint_words(const MakeTextureOptions& o) {
    // parvo's own word for its sharpening, after maketx's (whose sharpen_A is another algorithm).
    const std::string sharpen = o.pyramid.sharpen > 0 ? fmt::format("parvo_sharpen={:g} ", o.pyramid.sharpen) : "";
    if (o.fingerprint_extra) return *o.fingerprint_extra + sharpen;
    return std::string(to_string(o.pyramid.filter)) + " " + (o.pyramid.highlight_compress ? "highlightcomp=1 " : "") + sharpen;
}

}  // namespace

namespace {

// The hints and words prepare_source writes into the metadata (the shaped source's).
void stamp_source(ImageSpec& spec, const std::vector<double>& average, const std::vector<double>& constant,
                  const std::string& sha1, const MakeTextureOptions& o) {
    auto& md = spec.metadata;
    for (const char* k : {"oiio:SHA-1", "oiio:ConstantColor", "oiio:AverageColor", "SHA-1", "ConstantColor", "AverageColor"})
        md.erase(k);  // the source's hints describe other pixels
    md["oiio:AverageColor"] = join(average);
    if (!constant.empty()) md["oiio:ConstantColor"] = join(constant);
    if (!sha1.empty()) md["oiio:SHA-1"] = sha1;
    // OIIO trusts the hints only in files whose Software names OpenImageIO or maketx.
    md["Software"] = o.software.empty() ? std::string("maketx-compatible parvo ") + version_string() : o.software;
    md["textureformat"] = o.latlong ? "LatLong Environment" : "Plain Texture";
    md.erase("oiio:sampleborder"), md.erase("oiio:updirection");
    md.erase("planarconfig"), md.erase("PixarTextureFormat");  // the input's layout is not the output's
    if (o.prman || o.prman_metadata) md["PixarTextureFormat"] = md["textureformat"];
    if (o.prman) md["planarconfig"] = "separate";  // TIFF's PlanarConfig 2; OpenEXR ignores it
    if (o.latlong_border) md["oiio:sampleborder"] = "1", md["oiio:updirection"] = "y";
    for (const auto& [k, v] : o.attributes) md[k] = v;
}

}  // namespace

Json prepare_source(Image& src, const MakeTextureOptions& o) {
    std::vector<double> average, constant;
    Json j = shape_source(src, o.shape, o.write.tile, o.write.tile_h > 0 ? o.write.tile_h : o.write.tile, average, constant);
    if (o.pyramid.fix_nan != FixNan::none) {  // maketx repairs before the fingerprint (its stats skip them)
        std::size_t fixed = 0;
        Image repaired = repair_nonfinite(src, o.pyramid.fix_nan, fixed);
        if (fixed) src = std::move(repaired);
    }
    std::string sha1;
    if (o.fingerprint) {
        Stopwatch sw;
        sha1 = pixel_fingerprint(src, fingerprint_words(o));
        j["fingerprint_seconds"] = sw.seconds();
        j["fingerprint"] = sha1;
    }
    stamp_source(src.spec(), average, constant, sha1, o);
    return j;
}

// prepare_source over bands of rows, for a source the options do not reshape (no detection,
// channel count or names, repair): the same stats, in the same per-row sums, and the fingerprint
// of blocks of 256 rows (pixel_fingerprint's).
struct SourceScan::Impl {
    std::vector<Stats> st;            // per band, joined in order at the end
    std::vector<std::string> blocks;  // per band's fingerprint
    Image whole;  // a source of at most one block: fingerprinted whole
    std::vector<double> fingerprint_s;
    std::vector<NonFinite> nf;  // per band, its y in the image
};

SourceScan::SourceScan(int channels, int bands) : impl_(std::make_unique<Impl>()) {
    impl_->st.assign(std::size_t(bands), Stats(channels));
    impl_->blocks.resize(std::size_t(bands));
    impl_->fingerprint_s.assign(std::size_t(bands), 0.0);
    impl_->nf.resize(std::size_t(bands));
}
SourceScan::~SourceScan() = default;

void SourceScan::band(int i, const Image& rows, bool fingerprint) {
    Impl& m = *impl_;
    const Stats& st = m.st[std::size_t(i)] = pixel_stats(rows);
    const std::size_t finite = std::accumulate(st.finite.begin(), st.finite.end(), std::size_t(0));
    if (finite < std::size_t(rows.width()) * rows.height() * rows.channels()) {  // rare: find the first
        NonFinite& nf = m.nf[std::size_t(i)] = find_nonfinite(rows);
        nf.y += i * 256;  // the class's bands of 256 rows
    }
    if (!fingerprint) return;
    Stopwatch sw;
    if (m.blocks.size() == 1) m.whole = rows;
    else m.blocks[std::size_t(i)] = pixel_fingerprint(rows, "");
    m.fingerprint_s[std::size_t(i)] = sw.seconds();
}

Json SourceScan::finish(ImageSpec& spec, const MakeTextureOptions& o) {
    Impl& m = *impl_;
    Stats st = m.st[0];
    for (std::size_t i = 1; i < m.st.size(); ++i) st.join(m.st[i]);
    const std::vector<double> constant = st.min == st.max && whole_window(spec) ? st.min : std::vector<double>{};
    Json j = {{"constant", !constant.empty()}, {"opaque", false}, {"monochrome", false},
              {"channels", spec.channels}, {"channel_names", spec.channel_names}};
    std::string sha1;
    if (o.fingerprint) {
        Stopwatch sw;
        sha1 = m.whole.empty() ? fingerprint_of_blocks(m.blocks, fingerprint_words(o))
                               : pixel_fingerprint(m.whole, fingerprint_words(o));
        j["fingerprint_seconds"] = std::accumulate(m.fingerprint_s.begin(), m.fingerprint_s.end(), sw.seconds());
        j["fingerprint"] = sha1;
    }
    stamp_source(spec, st.mean(), constant, sha1, o);
    return j;
}

double SourceScan::max_abs() const {
    double m = 0;
    for (const Stats& st : impl_->st)
        for (std::size_t c = 0; c < st.min.size(); ++c)
            if (st.finite[c]) m = std::max({m, -st.min[c], st.max[c]});
    return m;
}

NonFinite SourceScan::nonfinite() const {
    NonFinite first;
    std::size_t n = 0;
    for (const NonFinite& nf : impl_->nf) {
        if (nf.count && !first.count) first = nf;
        n += nf.count;
    }
    first.count = n;
    return first;
}

void restate_hints(Image& level0, const MakeTextureOptions& o) {
    if (!o.color || o.color.data() || o.color.from == o.color.to) return;
    const Stats st = pixel_stats(level0);
    const bool constant = st.min == st.max;
    auto& md = level0.spec().metadata;
    md["oiio:AverageColor"] = join(st.mean());
    if (md.count("oiio:ConstantColor")) md["oiio:ConstantColor"] = join(st.min);
    if (!constant) md.erase("oiio:ConstantColor");
    if (md.count("oiio:SHA-1"))
        md["oiio:SHA-1"] = pixel_fingerprint(level0, fingerprint_words(o) + "colorconvert " + o.color.from + " " +
                                                         o.color.to + " ");
}

// What SourceScan::finish stamps, with hints of no value: the keys the file will carry, for a
// streamed build whose hints are measured as it goes (mkmip_stream.cpp's single pass).
void stamp_placeholder_hints(ImageSpec& spec, const MakeTextureOptions& o) {
    stamp_source(spec, std::vector<double>(std::size_t(spec.channels), 0.0), {}, "", o);
}

}  // namespace parvo
