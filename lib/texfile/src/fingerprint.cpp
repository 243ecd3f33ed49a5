// The pixel fingerprint maketx writes (oiio:SHA-1): OIIO's TextureSystem shares one cache entry
// between textures that carry the same one.
#include <parvo/texfile.h>

#include <nettle/sha1.h>
#include <tbb/parallel_for.h>

#include <cstring>
#include <string>
#include <vector>

namespace parvo {

namespace {

std::string hex_digest(sha1_ctx& ctx) {
    unsigned char d[SHA1_DIGEST_SIZE];
    sha1_digest(&ctx, SHA1_DIGEST_SIZE, d);
    static const char* digits = "0123456789ABCDEF";
    std::string s;
    for (unsigned char c : d) s += digits[c >> 4], s += digits[c & 15];
    return s;
}

// Row y as OIIO's float conversion gives it: integers times 1/max in float (not a division,
// whose last bit differs for half of the 8-bit values), half and float exactly.
void float_row(const Image& img, int y, float* out) {
    const std::size_t n = std::size_t(img.width()) * img.channels();
    switch (img.storage()) {
        case DataType::uint8: {
            const float k = 1.0f / 255.0f;
            for (std::size_t i = 0; i < n; ++i) out[i] = float(img.row<uint8_t>(y)[i]) * k;
            return;
        }
        case DataType::uint16: {
            const float k = 1.0f / 65535.0f;
            for (std::size_t i = 0; i < n; ++i) out[i] = float(img.row<uint16_t>(y)[i]) * k;
            return;
        }
        case DataType::uint32: {
            const float k = float(1.0 / 4294967295.0);
            for (std::size_t i = 0; i < n; ++i) out[i] = float(img.row<uint32_t>(y)[i]) * k;
            return;
        }
        default: img.get_row(y, out);
    }
}

std::string rows_digest(const Image& img, int y0, int y1) {
    sha1_ctx ctx;
    sha1_init(&ctx);
    std::vector<float> row(std::size_t(img.width()) * img.channels());
    for (int y = y0; y < y1; ++y) {
        float_row(img, y, row.data());
        sha1_update(&ctx, row.size() * sizeof(float), reinterpret_cast<const uint8_t*>(row.data()));
    }
    return hex_digest(ctx);
}

}  // namespace

std::string pixel_fingerprint(const Image& top, const std::string& extra) {
    constexpr int kBlock = 256;  // maketx's block: 256 rows, hashed apart, then their digests
    sha1_ctx ctx;
    sha1_init(&ctx);
    if (top.height() <= kBlock) {
        std::vector<float> row(std::size_t(top.width()) * top.channels());
        for (int y = 0; y < top.height(); ++y) {
            float_row(top, y, row.data());
            sha1_update(&ctx, row.size() * sizeof(float), reinterpret_cast<const uint8_t*>(row.data()));
        }
    } else {
        std::vector<std::string> blocks(std::size_t((top.height() + kBlock - 1) / kBlock));
        tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
            const int y0 = int(b) * kBlock;
            blocks[b] = rows_digest(top, y0, std::min(top.height(), y0 + kBlock));
        });
        for (const std::string& d : blocks) sha1_update(&ctx, d.size(), reinterpret_cast<const uint8_t*>(d.data()));
    }
    sha1_update(&ctx, extra.size(), reinterpret_cast<const uint8_t*>(extra.data()));
    return hex_digest(ctx);
}

}  // namespace parvo
