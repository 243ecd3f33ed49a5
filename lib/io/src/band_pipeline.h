// The one deflate band pipeline of parvo's tiled writers (io_exr_encode.cpp, io_tiff_write.cpp):
// a band (one row of tiles) per item, packed and deflated in parallel on oneTBB, written in
// file order. Shared by the io sources only: not a public header.
//
//   std::vector<Band> slots(band_slots());
//   run_bands(rows_of_tiles, slots, [&](int ty, Band& b) { ...append chunks, b.ends... },
//                                   [&](int ty, const Band& b) { ...write b's chunks... });
//
// At most slots.size() bands are in flight, so memory is bounded by that many bands whatever
// the image size; band i uses slot i % K and is written before band i + K starts.
#pragma once
#include <parvo/image.h>  // NoFill

#include <libdeflate.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <vector>

namespace parvo::detail {

using Bytes = std::vector<unsigned char, NoFill<unsigned char>>;

// A libdeflate compressor per thread, with scratch buffers reused across chunks (fresh zeroed
// buffers cost page faults that outweighed the copying).
struct Deflater {
    libdeflate_compressor* c = nullptr;
    std::unique_ptr<unsigned char[]> scratch;
    std::size_t scratch_size = 0;
    explicit Deflater(int level) : c(libdeflate_alloc_compressor(level)) {}
    ~Deflater() { libdeflate_free_compressor(c); }
    Deflater(const Deflater&) = delete;
    unsigned char* grow(std::size_t n) {
        if (scratch_size < n) scratch.reset(new unsigned char[scratch_size = n]);
        return scratch.get();
    }
    // Appends the zlib stream of src[0, n) to dst and returns its size.
    std::size_t zlib_append(const unsigned char* src, std::size_t n, Bytes& dst) {
        const std::size_t at = dst.size(), bound = libdeflate_zlib_compress_bound(c, n);
        dst.resize(at + bound);
        const std::size_t m = libdeflate_zlib_compress(c, src, n, dst.data() + at, bound);
        dst.resize(at + m);
        return m;
    }
};

// One band's encoded chunks, back to back; ends[i] is where chunk i ends.
struct Band {
    Bytes data;
    std::vector<std::size_t> ends;
};

// Rows pushed in order into bands of `lines` rows with `slots` bands in flight at most (the
// RowSink writers): push() copies rows where row(y) says, calls submit(band) once a band is
// full, and drain() first when a new band would find every slot busy; drain() writes the
// submitted bands and advances `written`.
struct BandCursor {
    int height = 0, lines = 1, slots = 1;
    int next = 0, submitted = 0, written = 0;
    template <class Row, class Submit, class Drain>
    void push(int n, const unsigned char* in, std::size_t row_bytes, Row&& row, Submit&& submit, Drain&& drain) {
        while (n > 0) {
            if (next == submitted * lines && submitted - written == slots) drain();
            const int band_end = std::min(height, (submitted + 1) * lines);
            const int k = std::min(n, band_end - next);
            std::memcpy(row(next), in, row_bytes * std::size_t(k));
            in += row_bytes * std::size_t(k), next += k, n -= k;
            if (next == band_end) submit(submitted++);
        }
    }
};

inline std::size_t band_slots() { return std::size_t(2 * tbb::info::default_concurrency() + 1); }

// encode(i, band) for bands 0 .. count-1 in parallel (band cleared first), write(i, band) in order
// (write gets the band mutable: a codec library may transform a chunk in place).
template <class Encode, class Write>
void run_bands(int count, std::vector<Band>& slots, Encode&& encode, Write&& write) {
    const int K = int(slots.size());
    int next = 0;
    tbb::parallel_pipeline(
        std::size_t(K),
        tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                        if (next == count) fc.stop();
                                        return next++;
                                    }) &
            tbb::make_filter<int, int>(tbb::filter_mode::parallel,
                                       [&](int i) {
                                           Band& b = slots[std::size_t(i % K)];
                                           b.data.clear();
                                           b.ends.clear();
                                           encode(i, b);
                                           return i;
                                       }) &
            tbb::make_filter<int, void>(tbb::filter_mode::serial_in_order,
                                        [&](int i) { write(i, slots[std::size_t(i % K)]); }));
}

}  // namespace parvo::detail
