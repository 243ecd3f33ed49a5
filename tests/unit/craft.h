// Test helpers that make broken or lying image files from good ones: byte access, truncation,
// bit flips, and header patches (PNG IHDR with its CRC, JPEG SOF, TIFF IFD, OpenEXR attributes).
#pragma once
#include <parvo/error.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace parvo::test {

inline std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

inline void spit(const std::string& path, const std::string& bytes) {
    // A fresh inode: ext4 flushes a file truncated and rewritten in place on close (auto_da_alloc),
    // which made thousands of rewrites crawl.
    std::remove(path.c_str());
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
}

inline void put_be32(std::string& b, std::size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = char(v >> (24 - 8 * i));
}
inline void put_be16(std::string& b, std::size_t at, uint16_t v) {
    b[at] = char(v >> 8);
    b[at + 1] = char(v);
}
inline void put_le32(std::string& b, std::size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = char(v >> (8 * i));
}
inline uint32_t get_le32(const std::string& b, std::size_t at) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(b[at + i])) << (8 * i);
    return v;
}
inline uint16_t get_le16(const std::string& b, std::size_t at) {
    return uint16_t(uint8_t(b[at]) | uint8_t(b[at + 1]) << 8);
}

inline uint32_t crc32(const char* p, std::size_t n) {
    uint32_t c = 0xffffffffu;
    for (std::size_t i = 0; i < n; ++i) {
        c ^= uint8_t(p[i]);
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

// A PNG whose IHDR claims w x h, CRC fixed so libpng believes it.
inline std::string png_claiming(std::string png, uint32_t w, uint32_t h) {
    // signature (8), length (4), "IHDR" (4), width, height, ...; CRC after the 13 data bytes.
    put_be32(png, 16, w);
    put_be32(png, 20, h);
    put_be32(png, 29, crc32(png.data() + 12, 17));
    return png;
}

// A JPEG whose frame header claims w x h.
inline std::string jpeg_claiming(std::string jpg, uint16_t w, uint16_t h) {
    for (std::size_t i = 2; i + 9 < jpg.size();) {
        if (uint8_t(jpg[i]) != 0xff) throw Error("jpeg_claiming: lost marker sync");
        const uint8_t m = uint8_t(jpg[i + 1]);
        const std::size_t len = std::size_t(uint8_t(jpg[i + 2])) << 8 | uint8_t(jpg[i + 3]);
        if (m >= 0xc0 && m <= 0xc2) {
            put_be16(jpg, i + 5, h);
            put_be16(jpg, i + 7, w);
            return jpg;
        }
        i += 2 + len;
    }
    throw Error("jpeg_claiming: no SOF marker");
}

// A little-endian TIFF whose first IFD claims w x h (tags 256/257 rewritten as LONG).
inline std::string tiff_claiming(std::string tif, uint32_t w, uint32_t h) {
    if (tif.compare(0, 2, "II") != 0) throw Error("tiff_claiming: not little-endian");
    const uint32_t ifd = get_le32(tif, 4);
    const uint16_t n = get_le16(tif, ifd);
    for (uint16_t k = 0; k < n; ++k) {
        const std::size_t e = ifd + 2 + 12u * k;
        const uint16_t tag = get_le16(tif, e);
        if (tag == 256 || tag == 257) {
            tif[e + 2] = 4, tif[e + 3] = 0;  // LONG
            put_le32(tif, e + 4, 1);
            put_le32(tif, e + 8, tag == 256 ? w : h);
        }
    }
    return tif;
}

// Where an OpenEXR attribute's value starts (after name, type and size), or npos.
inline std::size_t exr_attribute(const std::string& exr, const std::string& name, const std::string& type) {
    const std::string key = name + std::string(1, '\0') + type + std::string(1, '\0');
    const std::size_t p = exr.find(key);
    return p == std::string::npos ? p : p + key.size() + 4;
}

// An OpenEXR file whose data window is rewritten (the pixels stay as they were).
inline std::string exr_claiming(std::string exr, int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
    const std::size_t at = exr_attribute(exr, "dataWindow", "box2i");
    if (at == std::string::npos) throw Error("exr_claiming: no dataWindow");
    put_le32(exr, at, uint32_t(x0));
    put_le32(exr, at + 4, uint32_t(y0));
    put_le32(exr, at + 8, uint32_t(x1));
    put_le32(exr, at + 12, uint32_t(y1));
    return exr;
}

}  // namespace parvo::test
