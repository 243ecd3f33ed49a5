// Shared by the io sources only: not a public header.
#pragma once
#include <parvo/io.h>
#include <parvo/texfile.h>

#include <map>
#include <vector>

#include <string>


namespace parvo::detail {

// For "-", copies standard input to a temporary file (removed on destruction); otherwise a
// pass-through of the path.
class StdinFile {
public:
    explicit StdinFile(const std::string& path);
    ~StdinFile();
    StdinFile(const StdinFile&) = delete;
    StdinFile& operator=(const StdinFile&) = delete;
    const std::string& path() const { return path_; }

private:
    std::string path_;
    bool temp_ = false;
};

// Writes one image with OIIO to `file` (a temporary path); errors name `shown` (the destination).
void write_oiio(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);

// The OIIO name of a storage type, e.g. "uint8", "half".
const char* oiio_type_name(DataType t);

// A unique temporary path in `dir` (created empty), keeping the extension `ext`.
std::string make_temp_path(const std::string& dir, const std::string& base, const std::string& ext);

// OIIO's channel order for EXR's alphabetical names: R, G, B, A (Y first), then the rest.
std::vector<int> standard_channel_order(const std::vector<std::string>& names);

// OpenEXR through OpenEXR's C core (io_exr.cpp): validated headers, parallel chunk decoding.
ImageInfo probe_exr(const std::string& path, const ReadOptions& opt);
Image read_exr(const std::string& path, const ReadOptions& opt);

// Tiled MIP/RIP OpenEXR writer (io_exr_write.cpp).
void write_exr_tiled(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                     int nx, int ny, bool rip, Rounding rounding, const std::map<std::string, std::string>& attrs,
                     const TextureWriteOptions& o);

// The lossless ZIP family and uncompressed, encoded by us in parallel (io_exr_encode.cpp).
bool core_encodes(const std::string& compression);
void write_exr_tiled_core(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                          int nx, int ny, bool rip, Rounding rounding, const std::map<std::string, std::string>& attrs,
                          const TextureWriteOptions& o, DataType type);

}  // namespace parvo::detail
