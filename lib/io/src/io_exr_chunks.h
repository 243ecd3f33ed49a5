// What parvo's two OpenEXR writers share (io_exr_encode.cpp: tiled MIP/RIP; io_exr_scanline.cpp:
// plain scanline images): OpenEXR's C core writing through our own descriptor, and the ZIP
// chunk encoding. Shared by the io sources only: not a public header.
#pragma once
#include <utility>
#include "band_pipeline.h"

#include <OpenEXR/openexr.h>
#include <parvo/image.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo::detail {

// A write context on `file`, written with pwrite on our descriptor: the first failed write's
// errno becomes the message ("FILE: No space left on device"), where the core's own stream
// would only say that a write failed. Errors name `shown`.
class CoreWriter {
public:
    CoreWriter(const std::string& file, const std::string& shown);
    ~CoreWriter();
    CoreWriter(const CoreWriter&) = delete;
    CoreWriter& operator=(const CoreWriter&) = delete;
    exr_context_t ctx = nullptr;
    // Throws Error(shown, ...) unless r is success: the write error if there was one, else the
    // core's message after `what`.
    void check(exr_result_t r, const char* what);
    void finish();  // the chunk table, then close: throws on any failure

    std::string shown, message;
    int fd = -1, write_errno = 0;
};

// OpenEXR's ZIP chunk: bytes split into even and odd halves, delta-coded, deflated; a chunk that
// does not shrink is stored raw. Appends the chunk to `dst`.
void zip_chunk(Deflater& d, const unsigned char* data, std::size_t n, Bytes& dst);

// OpenEXR's PXR24 chunk for half or uint32 samples (es = 2 or 4), lossless for both: each span of
// `width` samples (a line's channel) as differences along x, split into byte planes, most
// significant first, deflated; a chunk that does not shrink is stored raw. Appends to `dst`.
void pxr24_chunk(Deflater& d, const unsigned char* data, std::size_t n, std::size_t width, std::size_t es, Bytes& dst);

// A file's channel order: alphabetical (by byte), as OpenEXR sorts them; order[k] is the image
// channel stored k-th.
std::vector<int> exr_channel_order(const std::vector<std::string>& names);

// OpenEXR's default ZIP level (OIIO asks OpenEXR for 4 too).
inline constexpr int kExrZipLevel = 4;

// "zip", "zips", "zip:N", "zips:N" (N = 1..9): {"zip" or "zips", N, or `level` when not given};
// "" is "zip". Anything else: {"", 0}. Throws UsageError for a ZIP name with a bad level.
std::pair<std::string, int> exr_zip(const std::string& compression, int level);

}  // namespace parvo::detail
