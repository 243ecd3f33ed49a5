// Building order-1 summed-area tables: storage choice, non-finite input, and the strip engine.
//
// The rows are cut into strips of fixed height (independent of the thread count, so float
// tables are bit-identical on any machine). A oneTBB pipeline runs, per strip: column totals
// (parallel), the running sum of totals above the strip (serial, in order), then the strip's
// rows (parallel): row prefix sums in registers, added to the column accumulator row. The
// strip's input is still in cache (L3) for the second read, and every output entry is written once.
#include "sat_float_kernel.h"
#include "sat_internal.h"
#include "sat_kernels.h"
#include "sat_strips.h"

#include <parvo/error.h>

#include <Imath/half.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sys/mman.h>

namespace parvo {
namespace detail {

SatBuffer::SatBuffer(std::size_t bytes) : n_(bytes) {
    constexpr std::size_t huge = std::size_t(2) << 20;
    const std::size_t align = bytes >= huge ? huge : 64;
    const std::size_t rounded = (bytes + align - 1) / align * align;
    p_ = static_cast<unsigned char*>(std::aligned_alloc(align, std::max<std::size_t>(rounded, align)));
    if (!p_) throw std::bad_alloc();
    if (align == huge) ::madvise(p_, rounded, MADV_NOHUGEPAGE);  // as detail::allocate_pixels
}
SatBuffer::~SatBuffer() { std::free(p_); }
SatBuffer& SatBuffer::operator=(SatBuffer&& o) noexcept {
    std::swap(p_, o.p_);
    std::swap(n_, o.n_);
    return *this;
}

std::size_t word_size(SatStorage s) {
    switch (s) {
        case SatStorage::exact32: case SatStorage::float32: return 4;
        case SatStorage::exact128: return 16;
        default: return 8;
    }
}
bool is_exact(SatStorage s) {
    return s == SatStorage::exact32 || s == SatStorage::exact64 || s == SatStorage::exact128;
}
int word_bits(SatStorage s) { return int(word_size(s) * 8); }
std::size_t SatData::word() const { return word_size(storage); }

double SatData::accumulation_error(int ch) const {
    if (is_exact(storage)) return 0.0;
    const double depth = double(w) + 2.0 * h + strips + 4;
    return depth * 0x1p-53 * abs_sum[ch] * 1.01;
}

std::uint64_t SatData::max_exact_area() const {
    if (!is_exact(storage)) return 0;
    if (max_code <= 0) return std::numeric_limits<std::uint64_t>::max();
    const double limit = std::ldexp(1.0, word_bits(storage) - (is_signed ? 1 : 0)) - 1;
    const double a = std::floor(limit / max_code);
    return a >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : std::uint64_t(a);
}

#if defined(__x86_64__)
bool kernels::avx2::available() {
    static const bool cpu = __builtin_cpu_supports("avx2");
    return cpu && !std::getenv("PARVO_NO_SIMD");  // the variable forces the scalar twins (tests)
}
#endif

i128 binom(std::int64_t x, int k) {
    // x (x-1) ... (x-k+1) / k!, exact: each partial product of j consecutive integers is
    // divisible by j!.
    i128 r = 1;
    for (int j = 0; j < k; ++j) r = r * (x - j) / (j + 1);
    return r;
}

namespace {

bool last_entry_finite(const SatData& d) {
    return with_word(d.storage, [&]<class W>() {
        if constexpr (std::is_floating_point_v<W>) {
            const W* e = d.row<W>(d.h) + std::size_t(d.w) * d.c;
            for (int ch = 0; ch < d.c; ++ch)
                if (!std::isfinite(e[ch])) return false;
        }
        return true;
    });
}

}  // namespace

double integer_max_code(DataType t) {
    switch (t) {
        case DataType::uint8: return 255.0;
        case DataType::uint16: return 65535.0;
        default: return 4294967295.0;
    }
}

namespace {

// Integer codes (uint8/16/32 input, or fixed-point quantised float) into modular words.
template <class InT, class W>
struct IntKernel {
    using In = InT;
    using A = W;
    using Word = W;
    static constexpr bool needs_scratch = false;
    const Image& img;
    bool stream = false;  // non-temporal table stores
    static constexpr std::uint32_t zero4[4] = {0, 0, 0, 0};
    const In* row(int y, In*) const { return img.row<In>(y); }
    bool strip_totals(int y0, int y1, A* tot) const {  // whole strips in registers where possible
        if constexpr (kernels::x86 && std::is_same_v<In, std::uint8_t> && std::is_same_v<W, std::uint32_t>) {
            if (!kernels::avx2::available()) return false;
            kernels::avx2::totals_u8_u32(img.row<In>(y0), img.row_bytes(), y1 - y0, tot, img.row_bytes());
            return true;
        }
        return false;
    }
    void totals(const In* in, A* tot, int w, int c) const { kernels::column_totals(in, tot, w, c); }
    void rows(const In* in, const A* prev, A* acc, Word* out, int w, int c, double*, double*) const {
        if constexpr (kernels::x86 && std::is_same_v<In, std::uint8_t> && std::is_same_v<W, std::uint32_t>) {
            if (c == 1 && kernels::avx512::available()) return kernels::avx512::row_u8_u32_c1(in, prev, acc, out, w, 0);
            if (c == 1 && kernels::avx2::available()) return kernels::avx2::row_u8_u32_c1(in, prev, acc, out, w, 0);
            if (c == 4 && kernels::avx2::available()) return kernels::avx2::row_u8_u32_c4(in, prev, acc, out, w, zero4);
        }
        kernels::sat_row_int(in, prev, acc, out, w, c);
    }
};

// Fixed point: float input quantised to int64 codes on the fly.
template <class W>
struct FixedKernel {
    using In = std::int64_t;
    using A = W;
    using Word = W;
    static constexpr bool needs_scratch = true;
    const Image& img;
    double inv_unit;
    bool stream = false;
    const In* row(int y, In* scratch) const {
        thread_local std::vector<double> tmp;
        tmp.resize(std::size_t(img.width()) * img.channels());
        img.get_row(y, tmp.data());
        for (std::size_t i = 0; i < tmp.size(); ++i) scratch[i] = std::llrint(tmp[i] * inv_unit);
        return scratch;
    }
    bool strip_totals(int, int, A*) const { return false; }
    void totals(const In* in, A* tot, int w, int c) const { kernels::column_totals(in, tot, w, c); }
    void rows(const In* in, const A* prev, A* acc, Word* out, int w, int c, double*, double*) const {
        kernels::sat_row_int(in, prev, acc, out, w, c);
    }
};


}  // namespace
}  // namespace detail

int exact_bits_needed(int width, int height, double max_code, int order, bool is_signed) {
    if (max_code <= 0) return 1;
    if (order <= 1) return int(std::ceil(std::log2(double(width) * height * max_code + 1))) + (is_signed ? 1 : 0);
    // Order m queries meet local m-fold sums over at most m*hmax + 2m + 1 texels per axis.
    const double hmax = std::max(width, height);
    const double span = std::log2(std::max(1.0, double(detail::binom(std::int64_t(order * hmax + 2 * order + 1), order))));
    return int(std::ceil(std::log2(max_code) + 2 * span + 0.01)) + 1;
}

SatStorage default_storage(const ImageSpec& spec, DataType input, int order) {
    if (is_integer(input)) {
        const int bits = exact_bits_needed(spec.width, spec.height, detail::integer_max_code(input), order, false);
        if (order == 1 && bits <= 32) return SatStorage::exact32;
        return bits <= 64 ? SatStorage::exact64 : SatStorage::exact128;
    }
    if (order > 1) return SatStorage::exact128;
    if (input == DataType::half) return SatStorage::exact64;  // build_sat checks it is lossless
    return input == DataType::float64 ? SatStorage::float64 : SatStorage::float32;
}

namespace detail {
void build_into(SatData& d, const Image& img, const std::function<void(double)>& progress, double vmax);

// The largest e such that codes round(v * 2^e) of |v| <= vmax keep every sum within `bits`.
int fixed_exponent(int w, int h, double vmax, int order, int bits) {
    if (!(vmax > 0)) return 62;
    int e = 62 - int(std::ceil(std::log2(vmax))) - 1;
    while (exact_bits_needed(w, h, std::ldexp(vmax, e), order, true) > bits || std::ldexp(vmax, e) > 0x1p62) --e;
    return e;
}

namespace {
// Rows in parallel (a serial pass was 8% of mksat's CPU at 4096² RGBA half); float rows hold
// half and float32 values exactly, double rows everything else.
template <class T>
double max_abs_rows(const Image& img) {
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, img.height()), 0.0,
        [&](const tbb::blocked_range<int>& r, double vmax) {
            std::vector<T> row(std::size_t(img.width()) * img.channels());
            for (int y = r.begin(); y < r.end(); ++y) {
                img.get_row(y, row.data());
                T m = 0;
                for (T v : row) m = std::max(m, std::abs(v));
                vmax = std::max(vmax, double(m));
            }
            return vmax;
        },
        [](double a, double b) { return std::max(a, b); });
}
}  // namespace

double max_abs_value(const Image& img) {
    const DataType t = img.storage();
    return t == DataType::half || t == DataType::float32 ? max_abs_rows<float>(img) : max_abs_rows<double>(img);
}
}  // namespace detail

Sat build_sat(const Image& src, const SatOptions& opt) { return build_sat(src, opt, Sat()); }

namespace detail {
namespace {

// The table's shape and names; recycle's buffer reused when its handle is the only one.
std::shared_ptr<SatData> new_table(const Image& src, const SatOptions& opt, Sat& recycle) {
    auto d = std::make_shared<SatData>();
    if (SatAccess::sole_handle(recycle)) {  // recycle's handle is the only one
        d->table = std::move(SatAccess::data(recycle).table);
        recycle = Sat();
    }
    d->w = src.width();
    d->h = src.height();
    d->c = src.channels();
    d->order = opt.order;
    d->input = src.storage();
    d->names = src.spec().channel_names;
    return d;
}

// One table's build after its shape: storage, fixed-point scale, then builds until it holds.
// `img` is what the table sums: the source, or its repair once non-finite values are found.
struct SatBuild {
    const Image& src;
    const SatOptions& opt;
    SatData* d;
    const Image* img = &src;
    Image fixed{};
    SatStorage st = SatStorage::automatic;  // as chosen, before the half-input rule

    // Non-finite input: float tables show it in their last entry (a NaN poisons everything
    // below and right of it), so the input is only scanned when that entry is not finite; the
    // fixed-point path scans anyway for its scale. False when there is none.
    bool repair_or_refuse() {
        const NonFinite nf = find_nonfinite(src);
        if (nf.count == 0) return false;
        if (opt.fix_nan == FixNan::none)
            throw Error(describe(nf, src) + "; a NaN poisons every entry below and right of it (a repair "
                                            "mode, black or box3, would replace them)",
                        Remedy::repair_nonfinite);
        fixed = parvo::repair_nonfinite(src, opt.fix_nan, d->repaired);
        img = &fixed;
        return true;
    }
    void choose_storage();
    double scan_for_fixed_point();
    void build_until_sound(double vmax);
};

// Storage as asked or chosen by input type; integer input checked against the word size.
void SatBuild::choose_storage() {
    st = opt.storage == SatStorage::automatic ? default_storage(src.spec(), d->input, opt.order) : opt.storage;
    if (opt.order > 1 && !is_exact(st))
        throw UsageError(fmt::format("order {} tables need exact storage (exact64 or exact128), not {}",
                                     opt.order, to_string(st)));
    d->storage = st;
    d->note = opt.storage == SatStorage::automatic ? "chosen by input type" : "requested";
    if (is_integer(d->input) && is_exact(st)) {
        const int bits = exact_bits_needed(d->w, d->h, integer_max_code(d->input), opt.order, false);
        if (opt.order > 1 && bits > word_bits(st))
            throw UsageError(fmt::format("an order-{} table of this {}x{} {} image needs {} bits; {} has {} "
                                         "(use exact128)",
                                         opt.order, d->w, d->h, to_string(d->input), bits, to_string(st), word_bits(st)));
        if (bits > word_bits(st)) d->wraps = true;
        if (bits > word_bits(st))
            d->note += fmt::format("; boxes over {} texels wrap ({} bits would hold every box)",
                                   std::uint64_t(std::ldexp(1.0, word_bits(st)) / integer_max_code(d->input)), bits);
    }
}

// Float input in exact storage is fixed point. Half values are all multiples of 2^-24, so
// a unit of 2^-24 or finer is lossless: automatic storage then makes half input exact.
// Returns max |v| when the input was scanned for it, else -1.
double SatBuild::scan_for_fixed_point() {
    double vmax = -1;
    if (!is_integer(d->input) && (is_exact(st) || (opt.storage == SatStorage::automatic && d->input == DataType::half))) {
        repair_or_refuse();
        vmax = max_abs_value(*img);
        if (opt.storage == SatStorage::automatic && d->input == DataType::half) {
            const SatStorage exact = opt.order == 1 ? SatStorage::exact64 : st;
            if (fixed_exponent(d->w, d->h, vmax, opt.order, word_bits(exact)) >= 24) {
                st = d->storage = exact;
                d->note = "half input: exact in fixed point (every half value is a multiple of 2^-24)";
            } else if (opt.order == 1) {
                st = d->storage = SatStorage::float64;
                d->note = "half input too large for exact64 fixed point: float64";
            }
        }
    }
    return vmax;
}

// Builds under the memory cap until the table holds: again after a repair of non-finite
// input, or in float64 when automatic storage's float32 sums overflow.
void SatBuild::build_until_sound(double vmax) {
    for (;;) {
        const double bytes = double(d->w + 1) * (d->h + 1) * d->c * word_size(d->storage);
        if (opt.max_memory > 0 && bytes > double(opt.max_memory))
            throw Error(fmt::format("a {}x{}x{} {} table needs {:.0f} MiB, over the memory cap of {} MiB",
                                    d->w, d->h, d->c, to_string(d->storage), bytes / 1048576.0, opt.max_memory >> 20),
                        Remedy::memory_cap);
        build_into(*d, *img, opt.progress, vmax);
        if (!is_exact(d->storage) && img == &src && !last_entry_finite(*d) && repair_or_refuse()) continue;
        // Overflow of finite sums: float32's shows in max |T| (inf), float64's too.
        if (d->storage == SatStorage::float32 || d->storage == SatStorage::float64) {
            const double limit = d->storage == SatStorage::float32 ? double(std::numeric_limits<float>::max())
                                                                   : std::numeric_limits<double>::max();
            int bad = -1;
            for (int ch = 0; ch < d->c; ++ch)
                if (!(d->max_abs[ch] <= limit)) bad = ch;
            if (bad >= 0) {
                if (opt.storage == SatStorage::automatic && d->storage == SatStorage::float32) {
                    d->storage = SatStorage::float64;
                    d->widened = true;
                    d->note = fmt::format("float32 would overflow (|sum| up to {:.3g} in channel {}): float64 used",
                                          d->max_abs[bad], d->names[bad]);
                    continue;
                }
                throw Error(fmt::format("the {} table overflows in channel {}: |sum| reaches {:.3g}, beyond {:.3g}{}",
                                        to_string(d->storage), d->names[bad], d->max_abs[bad], limit,
                                        d->storage == SatStorage::float32 ? "; float64 storage would hold it" : ""),
                            d->storage == SatStorage::float32 ? Remedy::float64_table : Remedy::none);
            }
        }
        break;
    }
}

}  // namespace
}  // namespace detail

Sat build_sat(const Image& src, const SatOptions& opt, Sat&& recycle) {
    using namespace detail;
    if (src.empty()) throw Error("cannot build a summed-area table of an empty image");
    if (opt.order < 1 || opt.order > 3) throw UsageError(fmt::format("order {} is not 1, 2 or 3", opt.order));
    if (opt.texture_values) {  // the values Texture's lookups read, summed as any float image
        SatOptions o = opt;
        o.texture_values = false;
        Sat s = build_sat(texture_values(src), o, std::move(recycle));
        SatData& made = SatAccess::data(s);  // just made: no other handle
        made.texture = true;
        made.source = src.spec().colorspace;
        return s;
    }
    std::shared_ptr<SatData> d = new_table(src, opt, recycle);
    SatBuild b{src, opt, d.get()};
    b.choose_storage();
    b.build_until_sound(b.scan_for_fixed_point());
    if (d->order > 1) integrate_repeatedly(*d);
    return SatAccess::make(std::move(d));
}

namespace detail {
namespace {

// Plain stores unless PARVO_SAT_STREAM=1 (tests): streaming stores measured 10-20% slower at
// every size tried (8-bit and float tables of 256 MiB to 2 GiB, AMD EPYC, oneTBB on 2 cores).
bool stream_stores() {
    const char* force = std::getenv("PARVO_SAT_STREAM");
    return force && *force == '1';
}

// Integer input in exact storage: the codes themselves, in modular words.
void build_integer(SatData& d, const Image& img, const std::function<void(double)>& progress, bool stream) {
    d.unit = 1.0 / integer_max_code(img.storage());
    d.max_code = integer_max_code(img.storage());
    d.is_signed = false;
    with_word(d.storage, [&]<class W>() {
        if constexpr (!std::is_floating_point_v<W>) {
            switch (img.storage()) {
                case DataType::uint8: run_strips(d, IntKernel<std::uint8_t, W>{img, stream}, progress); break;
                case DataType::uint16: run_strips(d, IntKernel<std::uint16_t, W>{img, stream}, progress); break;
                default: run_strips(d, IntKernel<std::uint32_t, W>{img, stream}, progress); break;
            }
        }
    });
    d.max_abs.assign(std::size_t(d.c), 0.0);
    d.abs_sum.assign(std::size_t(d.c), 0.0);
}

// Fixed point: the largest power-of-two scale whose sums still fit the word.
void build_fixed(SatData& d, const Image& img, const std::function<void(double)>& progress, double vmax) {
    if (vmax < 0) vmax = max_abs_value(img);
    const int e = fixed_exponent(d.w, d.h, vmax, d.order, word_bits(d.storage));
    d.lossless = img.storage() == DataType::half && e >= 24;
    d.unit = std::ldexp(1.0, -e);
    d.max_code = std::max(1.0, std::round(std::ldexp(vmax, e)));
    d.is_signed = true;
    with_word(d.storage, [&]<class W>() {
        if constexpr (std::is_integral_v<W> || std::is_same_v<W, u128>)
            run_strips(d, FixedKernel<W>{img, std::ldexp(1.0, e)}, progress);
    });
    d.max_abs.assign(std::size_t(d.c), 0.0);
    d.abs_sum.assign(std::size_t(d.c), 0.0);
}

// An estimate of each channel's mean (OffsetEstimate) into d.offset.
void estimate_offset(SatData& d, const Image& img) {
    OffsetEstimate est(d.w, d.h, d.c);
    std::vector<double> row(std::size_t(d.w) * d.c);
    for (int y = 0; y < d.h; ++y)
        if (est.wants(y)) img.get_row(y, row.data()), est.add(row.data());
    d.offset = est.offsets();
}

// Float storage: subtract an estimate of the mean (any value near it keeps |T| small; the
// bound uses sum |v - offset| for the offset actually used). Integer input is scaled to [0,1].
void build_float(SatData& d, const Image& img, const std::function<void(double)>& progress, bool stream) {
    d.unit = 1.0;
    d.max_code = 0;
    d.is_signed = true;
    estimate_offset(d, img);
    Row<double> offset_row(std::size_t(d.w) * d.c);
    for (std::size_t i = 0; i < offset_row.size(); ++i) offset_row[i] = d.offset[i % d.c];
    with_word(d.storage, [&]<class W>() {
        if constexpr (std::is_floating_point_v<W>) {
            if (img.storage() == DataType::float32)
                run_strips(d, FloatKernel<float, W>{img, d.offset.data(), stream, offset_row.data()}, progress);
            else
                run_strips(d, FloatKernel<double, W>{img, d.offset.data(), stream, offset_row.data()}, progress);
        }
    });
}

}  // namespace

void build_into(SatData& d, const Image& img, const std::function<void(double)>& progress, double vmax) {
    d.offset.assign(std::size_t(d.c), 0.0);
    const std::size_t bytes = std::size_t(d.w + 1) * (d.h + 1) * d.c * d.word();
    if (d.table.size() != bytes) d.table = SatBuffer(bytes);
    const bool stream = stream_stores();
    if (is_integer(img.storage()) && is_exact(d.storage)) return build_integer(d, img, progress, stream);
    if (is_exact(d.storage)) return build_fixed(d, img, progress, vmax);
    build_float(d, img, progress, stream);
}

}  // namespace detail
}  // namespace parvo
