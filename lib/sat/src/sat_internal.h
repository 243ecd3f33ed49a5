// Shared by the sat sources only: the table in memory and small helpers.
#pragma once
#include <parvo/io.h>
#include <parvo/sat.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

namespace parvo::detail {

using u128 = unsigned __int128;
using i128 = __int128;

// Uninitialised, 2 MiB-aligned storage (no huge pages: see detail::allocate_pixels): the builder
// writes every entry, so zero-filling first would only double the memory traffic.
class SatBuffer {
public:
    SatBuffer() = default;
    explicit SatBuffer(std::size_t bytes);
    ~SatBuffer();
    SatBuffer(SatBuffer&& o) noexcept : p_(o.p_), n_(o.n_) { o.p_ = nullptr, o.n_ = 0; }
    SatBuffer& operator=(SatBuffer&& o) noexcept;
    SatBuffer(const SatBuffer&) = delete;
    SatBuffer& operator=(const SatBuffer&) = delete;
    unsigned char* data() { return p_; }
    const unsigned char* data() const { return p_; }
    std::size_t size() const { return n_; }

private:
    unsigned char* p_ = nullptr;
    std::size_t n_ = 0;
};

struct SatData {
    int w = 0, h = 0, c = 0, order = 1;
    SatStorage storage = SatStorage::float64;
    DataType input = DataType::float32;
    bool is_signed = false;  // codes may be negative (fixed-point float input)
    bool lossless = false;   // fixed point that represents every input value exactly (half)
    double unit = 1;         // value of one code (exact storage); 1 for float storage
    double max_code = 0;     // largest |code| in the input (exact storage)
    int strips = 1;          // row strips of the build (enters the float64 bound)
    std::vector<std::string> names;
    std::vector<double> offset, abs_sum, max_abs;  // per channel: offset, sum |v-offset|, max |T|
    std::size_t repaired = 0;
    std::string note;
    bool wraps = false;    // exact storage too narrow for the largest boxes
    bool widened = false;  // automatic float32 overflowed: float64 used
    bool texture = false;    // texture values (linear, premultiplied), not the stored ones
    ColorSpace source = ColorSpace::raw;
    SatBuffer table;  // (h+1) rows of (w+1)*c words, row 0 and column 0 zero

    std::size_t word() const;
    std::size_t row_words() const { return std::size_t(w + 1) * c; }
    template <class T> T* row(int y) { return reinterpret_cast<T*>(table.data()) + std::size_t(y) * row_words(); }
    template <class T> const T* row(int y) const {
        return reinterpret_cast<const T*>(table.data()) + std::size_t(y) * row_words();
    }
    // Bound on any entry's accumulated rounding error (float storage), before storing.
    double accumulation_error(int ch) const;
    double entry_error(int ch) const;  // Sat::entry_error
    std::uint64_t max_exact_area() const;
};

// What Sat keeps private, for the builders and the file reader.
struct SatAccess {
    static SatData& data(const Sat& s) { return *s.d_; }
    static bool sole_handle(const Sat& s) { return s.d_ && s.d_.use_count() == 1; }
    static Sat make(std::shared_ptr<SatData> d) { return Sat(std::move(d)); }
};

double integer_max_code(DataType t);  // 255, 65535 or 2^32 - 1
// The largest e such that codes round(v * 2^e) of |v| <= vmax keep every sum within `bits`.
int fixed_exponent(int w, int h, double vmax, int order, int bits);
double max_abs_value(const Image& img);
// The file write_sat writes for a table: its spec (uint32 words, the description attribute).
ImageSpec sat_file_spec(const SatData& d, const std::map<std::string, std::string>& metadata);
int words_per_entry(SatStorage s);
// How write_sat and the streamed table write the file: EXR, in the table's words (`type`:
// float32 for float32 tables, else uint32). Tables of
// 32-bit integer words (exact sums, float64 bits) are PXR24: its differences along x turn the
// running sums back into column sums, which deflate shrinks (a 4096² RGBA half table: 151 MB
// against zip's 256 MB, 11% less time) where zip's byte deltas keep the carries; float32
// words are zip (PXR24 would round them to 24 bits). A pipe gets them uncompressed.
WriteOptions sat_write_options(const std::string& path, SatStorage s);
// Row y of texture_values(src) (sat_values.cpp), into width x channels floats.
void texture_row(const Image& src, int y, float* row);

std::size_t word_size(SatStorage s);
bool is_exact(SatStorage s);
int word_bits(SatStorage s);

// Applies fn.template operator()<Word>() for the storage's word type.
template <class Fn> decltype(auto) with_word(SatStorage s, Fn&& fn) {
    switch (s) {
        case SatStorage::exact32: return fn.template operator()<std::uint32_t>();
        case SatStorage::exact64: return fn.template operator()<std::uint64_t>();
        case SatStorage::exact128: return fn.template operator()<u128>();
        case SatStorage::float32: return fn.template operator()<float>();
        default: return fn.template operator()<double>();
    }
}

// The arithmetic a word type sums in: modular integers stay themselves, floats become double.
template <class W> struct SumOf { using type = W; };
template <> struct SumOf<float> { using type = double; };
template <class W> using Sum = typename SumOf<W>::type;

// A modular (or float) sum as a real number: unsigned unless the codes are signed.
template <class S> double to_real(S v, bool is_signed) {
    if constexpr (std::is_floating_point_v<S>) {
        return double(v);
    } else {
        using Signed = std::conditional_t<sizeof(S) == 16, i128, std::make_signed_t<S>>;
        return is_signed ? double(static_cast<long double>(static_cast<Signed>(v)))
                         : double(static_cast<long double>(v));
    }
}

// Binomial coefficient C(x, k) for any integer x (as a polynomial in x), k <= 3. In 128 bits:
// queries clamp centres to ±1e12, so the partial products reach 1e36 (they overflowed 64 bits
// for lookups far outside a clamped table: undefined behaviour, found by UBSan).
i128 binom(std::int64_t x, int k);

// Sums of the box-reconstructed texture in value units, for the quad integrator.
// rect: integer box [x0,x1)x[y0,y1) with wrap; `err` gets the bound (may be null).
void rect_sum(const SatData& d, long x0, long y0, long x1, long y1, Wrap wrap, double* out, double* err);
void box_integral(const SatData& d, double x0, double y0, double x1, double y1, Wrap wrap, double* out,
                  double* err);

// Repeated integration: turns an order-1 table into order d.order in place.
void integrate_repeatedly(SatData& d);

// Progress from worker threads: serialised and monotonic.
class ProgressSink {
public:
    ProgressSink(const std::function<void(double)>& fn, int total) : fn_(fn), total_(std::max(1, total)) {}
    void step() {
        const int done = ++done_;
        if (!fn_) return;
        std::lock_guard<std::mutex> lock(m_);
        if (done > shown_) {
            shown_ = done;
            fn_(double(done) / total_);
        }
    }

private:
    const std::function<void(double)>& fn_;
    int total_;
    std::atomic<int> done_{0};
    int shown_ = 0;
    std::mutex m_;
};

}  // namespace parvo::detail
