#include <parvo/image.h>

#include <parvo/detail/simd.h>

#include <Imath/half.h>
#include <fmt/format.h>
#include <sys/mman.h>

#include <cstdlib>
#include <new>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace parvo {

std::size_t type_size(DataType t) {
    switch (t) {
        case DataType::uint8: return 1;
        case DataType::uint16: case DataType::half: return 2;
        case DataType::uint32: case DataType::float32: return 4;
        case DataType::float64: return 8;
    }
    return 4;
}

bool is_integer(DataType t) {
    return t == DataType::uint8 || t == DataType::uint16 || t == DataType::uint32;
}

std::vector<std::string> default_channel_names(int n) {
    if (n == 1) return {"Y"};
    if (n == 2) return {"Y", "A"};
    std::vector<std::string> names = {"R", "G", "B", "A"};
    names.resize(std::min(n, 4));
    for (int c = 4; c < n; ++c) names.push_back("C" + std::to_string(c));
    return names;
}

namespace detail {

constexpr std::size_t kHugePage = std::size_t(2) << 20, kBig = std::size_t(4) << 20;

void* allocate_pixels(std::size_t bytes) {
    if (bytes < kBig) return ::operator new(bytes);
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    madvise(p, rounded, MADV_NOHUGEPAGE);  // advice only (see allocate_pixels in image.h)
    return p;
}

void free_pixels(void* p, std::size_t bytes) {
    if (bytes < kBig) ::operator delete(p);
    else std::free(p);
}

}  // namespace detail

Image::Image(int width, int height, int channels, DataType storage) { allocate(width, height, channels, storage, true); }

void Image::allocate(int width, int height, int channels, DataType storage, bool zero) {
    if (width <= 0 || height <= 0 || channels <= 0)
        throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                    std::to_string(channels) + " is empty");
    spec_.width = width;
    spec_.height = height;
    spec_.channels = channels;
    spec_.channel_names = default_channel_names(channels);
    spec_.alpha_channel = (channels == 2 || channels == 4) ? channels - 1 : -1;
    spec_.original_type = storage;
    spec_.data_window = spec_.display_window = Window{0, 0, width, height};
    storage_ = storage;
    const std::size_t n = std::size_t(width) * height * channels * type_size(storage);
    if (zero) data_.assign(n, 0);
    else data_.resize(n);
}

Image::Image(const ImageSpec& spec, DataType storage, Uninitialized) {
    allocate(spec.width, spec.height, spec.channels, storage, false);
    spec_ = spec;
    if (int(spec_.channel_names.size()) != spec_.channels) spec_.channel_names = default_channel_names(spec_.channels);
}

void Image::keep_rows(int height) {
    if (height <= 0 || height > spec_.height) throw Error(fmt::format("keep_rows: {} rows of {}", height, spec_.height));
    spec_.height = height;
    data_.resize(row_bytes() * std::size_t(height));  // the allocator keeps the block; the spare rows are few
}

Image::Image(const ImageSpec& spec, DataType storage) : Image(spec.width, spec.height, spec.channels, storage) {
    spec_ = spec;
    if (int(spec_.channel_names.size()) != spec_.channels) spec_.channel_names = default_channel_names(spec_.channels);
}

namespace {

template <class T> constexpr double unit_scale() { return double(std::numeric_limits<T>::max()); }

template <class T, class F> inline T quantize(F v) {
    // NaN -> 0; clamps to [0,1] before scaling, rounds to nearest.
    if (!(v > F(0))) return T(0);
    if (v >= F(1)) return std::numeric_limits<T>::max();
    return T(v * F(unit_scale<T>()) + F(0.5));
}

template <class F> void get_row_impl(const unsigned char* src, DataType t, std::size_t n, F* out) {
    switch (t) {
        case DataType::uint8: {
            auto* p = src;
            for (std::size_t i = 0; i < n; ++i) out[i] = F(p[i]) * F(1.0 / 255.0);
            break;
        }
        case DataType::uint16: {
            auto* p = reinterpret_cast<const uint16_t*>(src);
            for (std::size_t i = 0; i < n; ++i) out[i] = F(p[i]) * F(1.0 / 65535.0);
            break;
        }
        case DataType::uint32: {
            auto* p = reinterpret_cast<const uint32_t*>(src);
            for (std::size_t i = 0; i < n; ++i) out[i] = F(double(p[i]) / 4294967295.0);
            break;
        }
        case DataType::half: {
            auto* p = reinterpret_cast<const uint16_t*>(src);
            if constexpr (std::is_same_v<F, float>) {
                static const bool fast = detail::simd::available();
                if (fast) {
                    detail::simd::half_to_float(p, out, n);
                    break;
                }
            }
            for (std::size_t i = 0; i < n; ++i) {
                Imath::half h;
                h.setBits(p[i]);
                out[i] = F(float(h));
            }
            break;
        }
        case DataType::float32: {
            auto* p = reinterpret_cast<const float*>(src);
            for (std::size_t i = 0; i < n; ++i) out[i] = F(p[i]);
            break;
        }
        case DataType::float64: {
            auto* p = reinterpret_cast<const double*>(src);
            for (std::size_t i = 0; i < n; ++i) out[i] = F(p[i]);
            break;
        }
    }
}

template <class F> void set_row_impl(unsigned char* dst, DataType t, std::size_t n, const F* in) {
    switch (t) {
        case DataType::uint8:
            for (std::size_t i = 0; i < n; ++i) dst[i] = quantize<uint8_t>(in[i]);
            break;
        case DataType::uint16: {
            auto* p = reinterpret_cast<uint16_t*>(dst);
            for (std::size_t i = 0; i < n; ++i) p[i] = quantize<uint16_t>(in[i]);
            break;
        }
        case DataType::uint32: {
            auto* p = reinterpret_cast<uint32_t*>(dst);
            for (std::size_t i = 0; i < n; ++i) p[i] = quantize<uint32_t>(double(in[i]));
            break;
        }
        case DataType::half: {
            auto* p = reinterpret_cast<uint16_t*>(dst);
            if constexpr (std::is_same_v<F, float>) {  // F16C/NEON: the same bits as Imath (simd.h)
                static const bool fast = detail::simd::available();
                if (fast) {
                    detail::simd::float_to_half(in, p, n);
                    break;
                }
            }
            for (std::size_t i = 0; i < n; ++i) p[i] = Imath::half(float(in[i])).bits();
            break;
        }
        case DataType::float32: {
            auto* p = reinterpret_cast<float*>(dst);
            for (std::size_t i = 0; i < n; ++i) p[i] = float(in[i]);
            break;
        }
        case DataType::float64: {
            auto* p = reinterpret_cast<double*>(dst);
            for (std::size_t i = 0; i < n; ++i) p[i] = double(in[i]);
            break;
        }
    }
}

}  // namespace

void Image::get_row(int y, float* out) const {
    get_row_impl(data_.data() + y * row_bytes(), storage_, std::size_t(width()) * channels(), out);
}
void Image::get_row(int y, double* out) const {
    get_row_impl(data_.data() + y * row_bytes(), storage_, std::size_t(width()) * channels(), out);
}
void Image::set_row(int y, const float* in) {
    set_row_impl(data_.data() + y * row_bytes(), storage_, std::size_t(width()) * channels(), in);
}

float Image::get(int x, int y, int c) const {
    float v = 0.f;
    get_row_impl(data_.data() + y * row_bytes() + (std::size_t(x) * channels() + c) * type_size(storage_),
                 storage_, 1, &v);
    return v;
}

void Image::set(int x, int y, int c, float v) {
    set_row_impl(data_.data() + y * row_bytes() + (std::size_t(x) * channels() + c) * type_size(storage_),
                 storage_, 1, &v);
}

Image Image::converted(DataType storage) const {
    Image out(spec_, storage, Uninitialized{});
    if (storage == storage_) {
        std::memcpy(out.raw(), raw(), bytes());
        return out;
    }
    if (storage == DataType::float32 && storage_ != DataType::uint32 && storage_ != DataType::float64) {
        // Exactly what get_row(float*) gives, so a converted level and one read row by row hold
        // the same texels (a summed-area table file then matches the texture's own).
        tbb::parallel_for(0, height(), [&](int y) { get_row(y, out.row<float>(y)); });
        return out;
    }
    if (storage_ == DataType::float32 && storage == DataType::half) {  // as float_to_half: no double row
        tbb::parallel_for(0, height(), [&](int y) { out.set_row(y, row<float>(y)); });
        return out;
    }
    tbb::parallel_for(0, height(), [&](int y) {
        std::vector<double> tmp(std::size_t(width()) * channels());  // double keeps uint32 exact
        get_row(y, tmp.data());
        set_row_impl(out.data_.data() + y * out.row_bytes(), storage, tmp.size(), tmp.data());
    });
    return out;
}

}  // namespace parvo
