// parvo/image.h — an in-memory image: pixels, channels, windows, colour space. (layer: core)
//
// Pixels are interleaved (RGBARGBA...) rows, stored in one of a few types so an 8-bit 8192²
// texture stays 256 MiB instead of 1 GiB of float. Algorithms read and write rows as float:
//
//   parvo::Image img(w, h, 4, parvo::DataType::uint8);
//   std::vector<float> row(img.width() * img.channels());
//   img.get_row(y, row.data());     // uint8 -> [0,1] float, no colour conversion
//   img.set_row(y, row.data());     // float -> uint8 with rounding and clamping
//
// Pitfalls:
// - get_row/set_row never convert colour space: decode sRGB with parvo/color.h yourself.
// - Integer types map to [0,1] (uint8 /255, uint16 /65535, uint32 /4294967295); set_row clamps
//   and rounds to nearest, so NaN becomes 0. Float types keep values as they are.
// - `data_window` is where the pixels are, relative to the `display_window` origin (OpenEXR).
#pragma once
#include <parvo/enums.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <utility>
#include <string>
#include <vector>

namespace parvo {

enum class DataType { uint8, uint16, uint32, half, float32, float64 };
template <> struct EnumNames<DataType> {
    static constexpr std::string_view what = "data type";
    static constexpr std::pair<DataType, std::string_view> names[] = {
        {DataType::uint8, "uint8"}, {DataType::uint16, "uint16"}, {DataType::uint32, "uint32"},
        {DataType::half, "half"},   {DataType::float32, "float"}, {DataType::float64, "double"}};
};
std::size_t type_size(DataType t);
bool is_integer(DataType t);

// How pixel values relate to light. `raw` data (heights, normals, SAT sums) is never converted.
enum class ColorSpace { linear, srgb, raw };
template <> struct EnumNames<ColorSpace> {
    static constexpr std::string_view what = "colour space";
    static constexpr std::pair<ColorSpace, std::string_view> names[] = {
        {ColorSpace::linear, "linear"}, {ColorSpace::srgb, "srgb"}, {ColorSpace::raw, "raw"}};
};

struct Window {
    int x = 0, y = 0, width = 0, height = 0;
    bool operator==(const Window&) const = default;
};

struct ImageSpec {
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;  // "R","G","B","A" by default
    int alpha_channel = -1;                  // index into channels, -1 if none
    bool alpha_premultiplied = false;        // true: colour already multiplied by alpha
    ColorSpace colorspace = ColorSpace::linear;
    DataType original_type = DataType::float32;  // the file's type, for writing back
    Window data_window, display_window;
    std::map<std::string, std::string> metadata;  // string-valued attributes, kept on write
};

// Tag for images whose every pixel the caller writes at once: no zero fill (on a 4096² level the
// fill and its page faults cost more than the filter).
struct Uninitialized {};

namespace detail {
// Blocks of 4 MiB and more come 2 MiB-aligned and without transparent huge pages: on a VM that
// hands freed memory back to its host, a new 2 MiB page is cleared at ~0.4 GB/s against ~1.5 GB/s
// for 4 KiB pages (measured here); mksat 4096² RGBA went 3.39 -> 2.82 s, mkmip lanczos 2.85 -> 2.54.
void* allocate_pixels(std::size_t bytes);
void free_pixels(void* p, std::size_t bytes);
}  // namespace detail

// An allocator whose resize leaves new elements unwritten (vector<T, NoFill<T>>).
template <class T> struct NoFill : std::allocator<T> {
    template <class U> struct rebind { using other = NoFill<U>; };
    NoFill() = default;
    template <class U> NoFill(const NoFill<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(detail::allocate_pixels(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { detail::free_pixels(p, n * sizeof(T)); }
    void construct(T* p) noexcept { ::new (static_cast<void*>(p)) T; }
    template <class... A> void construct(T* p, A&&... a) { ::new (static_cast<void*>(p)) T(std::forward<A>(a)...); }
};

class Image {
public:
    Image() = default;
    Image(int width, int height, int channels, DataType storage = DataType::float32);
    Image(const ImageSpec& spec, DataType storage);
    Image(const ImageSpec& spec, DataType storage, Uninitialized);

    int width() const { return spec_.width; }
    int height() const { return spec_.height; }
    int channels() const { return spec_.channels; }
    bool empty() const { return data_.empty(); }
    DataType storage() const { return storage_; }
    const ImageSpec& spec() const { return spec_; }
    ImageSpec& spec() { return spec_; }  // for metadata and names; don't change sizes here
    std::size_t row_bytes() const { return std::size_t(width()) * channels() * type_size(storage_); }
    std::size_t bytes() const { return data_.size(); }

    void get_row(int y, float* out) const;    // width*channels floats
    void set_row(int y, const float* in);
    void get_row(int y, double* out) const;
    float get(int x, int y, int c) const;      // convenient, slow
    void set(int x, int y, int c, float v);

    // Typed access; T must match storage() (uint8_t, uint16_t, uint32_t, uint16_t for half bits,
    // float, double).
    template <class T> T* row(int y) { return reinterpret_cast<T*>(data_.data() + y * row_bytes()); }
    template <class T> const T* row(int y) const {
        return reinterpret_cast<const T*>(data_.data() + y * row_bytes());
    }
    void* raw() { return data_.data(); }
    const void* raw() const { return data_.data(); }

    Image converted(DataType storage) const;  // same pixels in another storage type
    // Drops the rows from `height` on: for a reader that decodes into spare rows below the image.
    void keep_rows(int height);

private:
    ImageSpec spec_;
    DataType storage_ = DataType::float32;
    std::vector<unsigned char, NoFill<unsigned char>> data_;  // the zeroing constructors fill
    void allocate(int width, int height, int channels, DataType storage, bool zero);
};

// Default channel names for n channels: Y, YA, RGB, RGBA, then RGBA + C4, C5...
std::vector<std::string> default_channel_names(int n);

}  // namespace parvo
