// The pixel fingerprint maketx writes (oiio:SHA-1): OIIO's TextureSystem shares one cache entry
// between textures that carry the same one.
#include <parvo/texfile.h>

#include <openssl/evp.h>
#include <tbb/parallel_for.h>

#include <parvo/error.h>

#include <cstring>
#include <string>
#include <vector>

namespace parvo {

namespace {

// OpenSSL's SHA-1 (SHA-NI where the CPU has it: 7x nettle's on this kind of machine).
class Sha1 {
public:
    Sha1() : ctx_(EVP_MD_CTX_new()) {
        if (!ctx_ || EVP_DigestInit_ex(ctx_, EVP_sha1(), nullptr) != 1) throw Error("SHA-1 is not available");
    }
    ~Sha1() { EVP_MD_CTX_free(ctx_); }
    Sha1(const Sha1&) = delete;
    Sha1& operator=(const Sha1&) = delete;
    void update(const void* data, std::size_t n) { EVP_DigestUpdate(ctx_, data, n); }
    std::string hex() {
        unsigned char d[EVP_MAX_MD_SIZE];
        unsigned n = 0;
        EVP_DigestFinal_ex(ctx_, d, &n);
        static const char* digits = "0123456789ABCDEF";
        std::string s;
        for (unsigned i = 0; i < n; ++i) s += digits[d[i] >> 4], s += digits[d[i] & 15];
        return s;
    }

private:
    EVP_MD_CTX* ctx_;
};

// Row y as OIIO's float conversion gives it: integers times 1/max in float (not a division,
// whose last bit differs for half of the 8-bit values), half and float exactly.
template <class T> void scaled(const T* in, std::size_t n, float k, float* out) {
    for (std::size_t i = 0; i < n; ++i) out[i] = float(in[i]) * k;
}

void float_row(const Image& img, int y, float* out) {
    const std::size_t n = std::size_t(img.width()) * img.channels();
    switch (img.storage()) {
        case DataType::uint8: return scaled(img.row<uint8_t>(y), n, 1.0f / 255.0f, out);
        case DataType::uint16: return scaled(img.row<uint16_t>(y), n, 1.0f / 65535.0f, out);
        case DataType::uint32: return scaled(img.row<uint32_t>(y), n, float(1.0 / 4294967295.0), out);
        default: img.get_row(y, out);
    }
}

void hash_rows(Sha1& sha, const Image& img, int y0, int y1) {
    std::vector<float> row(std::size_t(img.width()) * img.channels());
    for (int y = y0; y < y1; ++y) {
        if (img.storage() == DataType::float32) {
            sha.update(img.row<float>(y), row.size() * sizeof(float));  // already the bytes hashed
            continue;
        }
        float_row(img, y, row.data());
        sha.update(row.data(), row.size() * sizeof(float));
    }
}

}  // namespace

std::string pixel_fingerprint(const Image& top, const std::string& extra) {
    constexpr int kBlock = 256;  // maketx's block: 256 rows, hashed apart, then their digests
    Sha1 sha;
    if (top.height() <= kBlock) {
        hash_rows(sha, top, 0, top.height());
    } else {
        std::vector<std::string> blocks(std::size_t((top.height() + kBlock - 1) / kBlock));
        tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
            const int y0 = int(b) * kBlock;
            Sha1 block;
            hash_rows(block, top, y0, std::min(top.height(), y0 + kBlock));
            blocks[b] = block.hex();
        });
        for (const std::string& d : blocks) sha.update(d.data(), d.size());
    }
    sha.update(extra.data(), extra.size());
    return sha.hex();
}

std::string fingerprint_of_blocks(const std::vector<std::string>& digests, const std::string& extra) {
    Sha1 sha;
    for (const std::string& d : digests) sha.update(d.data(), d.size());
    sha.update(extra.data(), extra.size());
    return sha.hex();
}

}  // namespace parvo
