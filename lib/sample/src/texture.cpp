// Texture: levels converted once to float linear premultiplied RGBA, for fast lookups.
#include <parvo/detail/naming.h>

#include <parvo/color.h>
#include <parvo/error.h>
#include <parvo/stopwatch.h>
#include <parvo/sample.h>
#include <parvo/texfile.h>

#include "sample_internal.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

namespace parvo {

namespace {

constexpr float kLimit = 1e38f;  // |texel| bound: differences of two texels stay finite

// The source channel of each RGBA texel channel, -1 for none (colour 0, alpha 1): the first
// three non-alpha channels, grey replicated. Texture levels and table files share it.
std::array<int, 4> rgba_sources(int nc, int alpha) {
    int col[3] = {0, 0, 0}, ncol = 0;
    for (int c = 0; c < nc && ncol < 3; ++c)
        if (c != alpha) col[ncol++] = c;
    if (ncol == 1) col[1] = col[2] = col[0];  // grey: replicate
    std::array<int, 4> src{-1, -1, -1, alpha};
    for (int k = 0; k < 3; ++k) src[std::size_t(k)] = (k < ncol || ncol == 1) ? col[k] : -1;
    return src;
}

TexLevel to_level(const Image& img, std::size_t& nonfinite) {
    const ImageSpec& s = img.spec();
    const int w = img.width(), h = img.height(), nc = img.channels();
    const std::array<int, 4> src = rgba_sources(nc, s.alpha_channel);
    TexLevel L;
    L.width = w;
    L.height = h;
    L.texels.resize(std::size_t(w) * h * 4);
    std::atomic<std::size_t> bad{0};
    tbb::parallel_for(0, h, [&](int y) {
        std::vector<float> row(std::size_t(w) * nc);
        img.get_row(y, row.data());
        decode_row(s, row.data(), w, true);
        std::size_t n_bad = 0;
        for (int x = 0; x < w; ++x) {
            const float* p = row.data() + std::size_t(x) * nc;
            float* q = L.texels.data() + (std::size_t(y) * w + x) * 4;
            for (int c = 0; c < 4; ++c) q[c] = src[std::size_t(c)] >= 0 ? p[src[std::size_t(c)]] : (c == 3 ? 1.f : 0.f);
            for (int c = 0; c < 4; ++c) {
                if (std::isnan(q[c])) q[c] = 0.f, ++n_bad;
                q[c] = std::clamp(q[c], -kLimit, kLimit);
            }
        }
        bad += n_bad;
    });
    nonfinite += bad;
    return L;
}

// Level 0's summed-area tables over the channels that vary. A channel equal to an earlier one
// everywhere (grey in RGB) reads that one's sums; a constant is not summed unless black edges
// make it vary (0 excepted).
detail::SatTable make_sat_table(const TexLevel& L, const Wrap& wrap, int order) {
    Stopwatch sw;
    const std::size_t n = std::size_t(L.width) * L.height;
    const float* t = L.texels.data();
    const bool black = wrap.s == WrapMode::black || wrap.t == WrapMode::black;
    bool varies[4] = {}, differs[4][4] = {};
    float peak[4] = {};
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = t + i * 4;
        for (int k = 0; k < 4; ++k) {
            varies[k] = varies[k] || p[k] != t[k];
            peak[k] = std::max(peak[k], std::abs(p[k]));
            for (int j = 0; j < k; ++j) differs[k][j] = differs[k][j] || p[k] != p[j];
        }
    }
    detail::SatTable st;
    std::vector<int> summed;  // texel channel of each summed channel
    int which[4] = {-1, -1, -1, -1};  // summed channel of each texel channel
    for (int k = 0; k < 4; ++k) {
        st.value[k] = t[k];
        if (!varies[k] && !(black && t[k] != 0)) continue;
        for (int j = 0; j < k && which[k] < 0; ++j)
            if (which[j] >= 0 && !differs[k][j]) which[k] = which[j];
        if (which[k] < 0) which[k] = int(summed.size()), summed.push_back(k);
    }
    // One table for all summed channels at order 1 (float storage is relative); at order 2 one
    // per group of channels within 2^16 of each other's magnitude.
    std::vector<std::vector<int>> groups;  // summed channel indices
    for (int i = 0; i < int(summed.size()); ++i) {
        auto near = [&](const std::vector<int>& g) {
            const float a = peak[summed[std::size_t(g[0])]], b = peak[summed[std::size_t(i)]];
            return order == 1 || std::abs(std::ilogb(a + 1e-30f) - std::ilogb(b + 1e-30f)) <= 16;
        };
        auto g = std::find_if(groups.begin(), groups.end(), near);
        if (g == groups.end()) groups.push_back({i});
        else g->push_back(i);
    }
    std::vector<int> position(summed.size());  // in the concatenated table outputs
    int at = 0;
    for (const std::vector<int>& g : groups) {
        const int nc = int(g.size());
        Image img(L.width, L.height, nc, DataType::float32);
        tbb::parallel_for(0, L.height, [&](int y) {
            float* row = img.row<float>(y);
            for (int x = 0; x < L.width; ++x)
                for (int c = 0; c < nc; ++c) row[std::size_t(x) * nc + c] = L.texel(x, y)[summed[std::size_t(g[c])]];
        });
        SatOptions o;
        o.order = order;  // auto: float32 mean-offset at order 1
        // Order 2 is fixed point: exact64 (half the memory and arithmetic of exact128) while its
        // unit stays below 2^-20 of the group's largest value (up to about 1024² texels).
        float top = 0;
        for (int k : g) top = std::max(top, peak[summed[std::size_t(k)]]);
        if (order == 2)
            o.storage = exact_bits_needed(L.width, L.height, std::ldexp(double(top), 20) + 1, 2, true) <= 64
                            ? SatStorage::exact64
                            : SatStorage::exact128;
        st.sats.push_back(build_sat(img, o));
        for (int c = 0; c < nc; ++c) position[std::size_t(g[c])] = at++;
    }
    for (int k = 0; k < 4; ++k) st.src[k] = which[k] >= 0 ? position[std::size_t(which[k])] : -1;
    st.seconds = sw.seconds();
    return st;
}

// A table file's channels (the source's) read the way to_level fills RGBA.
detail::SatTable file_table(const Sat& file, const std::string& name, int alpha, int order) {
    if (file.order() < order)
        throw UsageError(fmt::format("{}: an order-{} summed-area table; sat-tent lookups need order 2", name,
                                     file.order()), Remedy::table_order2);
    detail::SatTable st;
    st.sats = {file};
    const std::array<int, 4> src = rgba_sources(file.channels(), alpha);
    std::copy(src.begin(), src.end(), st.src);
    st.value[3] = 1.f;
    return st;
}

}  // namespace

struct TextureBuilder {
    static Texture from(const std::vector<const Image*>& mip, const RipMap* rip, Wrap wrap, const ChainPlace& place) {
        if (mip.empty() && !rip) throw Error("texture has no levels");
        Texture t;
        t.wrap_ = wrap;
        t.place_ = place;
        for (const Image* img : mip) t.mip_.push_back(to_level(*img, t.nonfinite_));
        if (rip) {
            t.rip_nx_ = rip->nx;
            t.rip_ny_ = rip->ny;
            for (const Image& img : rip->levels) t.rip_.push_back(to_level(img, t.nonfinite_));
            if (mip.empty())
                for (int k = 0; k < std::min(rip->nx, rip->ny); ++k) t.mip_.push_back(t.rip(k, k));
        }
        const ImageSpec& s = mip.empty() ? rip->levels[0].spec() : mip[0]->spec();
        t.channels_ = s.channels;
        t.colorspace_ = s.colorspace;
        t.names_ = s.channel_names;
        t.alpha_ = s.alpha_channel;
        t.finish();
        return t;
    }
};

Texture::Texture(const std::vector<Image>& mip_levels, Wrap wrap, const ChainPlace& place) {
    std::vector<const Image*> p;
    for (const Image& img : mip_levels) p.push_back(&img);
    *this = TextureBuilder::from(p, nullptr, wrap, place);
}

Texture::Texture(const Pyramid& p) : Texture(p.levels, p.wrap, {p.first_level, p.full_width, p.full_height}) {}

Texture::Texture(const RipMap& r) { *this = TextureBuilder::from({}, &r, r.wrap, {}); }

void Texture::finish() {
    if (place_.width <= 0 || place_.height <= 0) place_ = {0, mip_[0].width, mip_[0].height};
    if (place_.first < 0 || place_.width < mip_[0].width || place_.height < mip_[0].height)
        throw Error(fmt::format("texture levels from level {} of {}x{} cannot start with {}x{}", place_.first,
                                place_.width, place_.height, mip_[0].width, mip_[0].height));
    for (std::size_t k = 1; k < mip_.size(); ++k)
        if (mip_[k].width > mip_[k - 1].width || mip_[k].height > mip_[k - 1].height)
            throw Error("texture levels must get smaller from the finest to the coarsest");
    const TexLevel& c = mip_.back();
    double sum[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < c.texels.size(); ++i) sum[i % 4] += c.texels[i];
    const double n = double(c.width) * c.height;
    for (int k = 0; k < 4; ++k) mean_[std::size_t(k)] = float(sum[k] / n);
    sat_ = std::make_shared<detail::SatCache>();  // tables of these levels, none built yet
}

const detail::SatTable& Texture::sat_table(int order) const {
    if (!sat_ || mip_.empty()) throw Error("empty texture");
    if (order < 1 || order > 2) throw UsageError("summed-area table lookups are of order 1 (box) or 2 (tent)");
    std::lock_guard<std::mutex> lock(sat_->m);
    auto& slot = sat_->order[order - 1];
    if (!slot)
        slot = std::make_unique<detail::SatTable>(sat_->file.empty() ? make_sat_table(mip_[0], wrap_, order)
                                                                     : file_table(sat_->file, sat_->name, alpha_, order));
    return *slot;
}

void Texture::use_sat(const Sat& table, const std::string& name) {
    if (mip_.empty()) throw Error("empty texture");
    if (table.width() != width() || table.height() != height())
        throw Error(name, fmt::format("a summed-area table of {}x{} texels, the texture has {}x{}", table.width(),
                                      table.height(), width(), height()));
    if (table.channel_names() != names_)
        throw Error(name, fmt::format("the table's channels ({}) are not the texture's ({})",
                                      fmt::join(table.channel_names(), ","), fmt::join(names_, ",")));
    if (!table.texture_values())
        throw Error(name, "the table sums stored values, not texture values", Remedy::texture_table);
    if (table.source_colorspace() != colorspace_)
        throw Error(name, fmt::format("the table was made from {} values, the texture is {}",
                                      to_string(table.source_colorspace()), to_string(colorspace_)),
                    Remedy::table_colorspace);
    sat_ = std::make_shared<detail::SatCache>();
    sat_->file = table;
    sat_->name = name;
}

bool Texture::sat_from_file() const { return sat_ && !sat_->file.empty(); }

double Texture::sat_seconds(int order) const {
    if (!sat_ || order < 1 || order > 2) return 0;
    std::lock_guard<std::mutex> lock(sat_->m);
    return sat_->order[order - 1] ? sat_->order[order - 1]->seconds : 0.0;
}

std::size_t Texture::sat_bytes(int order) const {
    if (!sat_ || order < 1 || order > 2) return 0;
    std::lock_guard<std::mutex> lock(sat_->m);
    const auto& t = sat_->order[order - 1];
    std::size_t bytes = 0;
    if (t)
        for (const Sat& s : t->sats) bytes += s.table_bytes();
    return bytes;
}

Texture Texture::load(const std::string& path, const TextureOptions& opt) {
    PyramidOptions po = opt.pyramid;
    if (!po.storage) po.storage = DataType::float32;  // in memory: no requantisation per level
    if (path == "-") {  // standard input can be read once: one image, its pyramid built here
        Image img = read_image(path, opt.read);
        if (opt.to_linear) img = opt.to_linear(std::move(img));
        if (opt.wrap) po.wrap = *opt.wrap;
        if (opt.rip) return Texture(build_rip(std::move(img), po));
        return Texture(build_mip(std::move(img), po));
    }
    const ImageInfo info = probe_image(path, opt.read);
    if (info.format == "openexr" && info.tiled && info.levels.size() > 1) {
        std::optional<RipMap> rip;
        try {
            rip = read_rip(path, opt.read);
        } catch (const Error&) {  // not RIP-mapped: a MIP file, read below
        }
        if (rip) {
            if (opt.wrap) rip->wrap = *opt.wrap;
            if (opt.to_linear)
                for (Image& img : rip->levels) img = opt.to_linear(std::move(img));
            return Texture(*rip);
        }
    }
    Pyramid p = read_pyramid(path, opt.read);  // MIP levels, Williams layout, or one plain image
    if (opt.wrap) p.wrap = *opt.wrap;
    po.wrap = p.wrap;
    if (opt.to_linear)
        for (Image& img : p.levels) img = opt.to_linear(std::move(img));
    // One level 0 is a plain image; one level of a chain (first_level > 0) is used as it is.
    if (p.levels.size() == 1 && p.first_level == 0 && (p.levels[0].width() > 1 || p.levels[0].height() > 1)) {
        Image img = std::move(p.levels[0]);  // a plain image: the pyramid is built here
        if (opt.rip) return Texture(detail::naming_file(path, [&] { return build_rip(std::move(img), po); }));
        return Texture(detail::naming_file(path, [&] { return build_mip(std::move(img), po); }));
    }
    std::vector<const Image*> levels;
    for (const Image& img : p.levels) levels.push_back(&img);
    const ChainPlace place{p.first_level, p.full_width, p.full_height};
    if (!opt.rip) return TextureBuilder::from(levels, nullptr, p.wrap, place);
    const RipMap rip = build_rip(p.levels[0], po);  // a MIP file asked for RIP lookups too
    return TextureBuilder::from(levels, &rip, p.wrap, place);
}

void Texture::reference(double u, double v, double out[4]) const {
    const TexLevel& L = mip_[0];
    const double x = u * L.width - 0.5, y = v * L.height - 0.5;
    const double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
    const int xi[2] = {wrap_coord(x0, L.width, wrap_.s), wrap_coord(x0 + 1, L.width, wrap_.s)};
    const int yi[2] = {wrap_coord(y0, L.height, wrap_.t), wrap_coord(y0 + 1, L.height, wrap_.t)};
    const double wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy};
    for (int c = 0; c < 4; ++c) out[c] = 0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            if (xi[i] < 0 || yi[j] < 0) continue;  // black border
            const float* p = L.texel(xi[i], yi[j]);
            for (int c = 0; c < 4; ++c) out[c] += wx[i] * wy[j] * double(p[c]);
        }
}

}  // namespace parvo
