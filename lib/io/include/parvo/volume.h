// parvo/volume.h — a 3D grid of float voxels, written as OpenVDB or as a stack of images. (layer: io)
//
//   parvo::Volume v(64, 64, 64, 3);   v.at(x, y, z)[c] = ...;
//   v.origin = {0, 0, 0};  v.voxel = {1.0 / 64, 1.0 / 64, 1.0 / 64};   // world placement
//   parvo::write_vdb("marble.vdb", v, "Cd");            // Vec3s grid "Cd" (1 channel: float)
//   parvo::write_slices("slice_%03d.png", v, {});       // one image per z, through write_image
//   parvo::Volume back = parvo::read_vdb("marble.vdb"); // read with OpenImageIO's VDB reader
//
// Voxel (x, y, z) covers world [origin + (x, y, z)·voxel, origin + (x+1, y+1, z+1)·voxel]; in the
// VDB file index (x, y, z) has its centre at origin + (x + ½)·voxel, as OpenVDB expects.
// Values are written as they are (sRGB-encoded ramp colours stay encoded: `colorspace` says so
// and is stored as grid metadata and in each slice). Slices must name one %d (printf) field.
// Pitfall: OpenVDB stores only voxels unlike `background` (0): it is sparse, not a dense copy.
#pragma once
#include <parvo/image.h>
#include <parvo/io.h>
#include <parvo/vec.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo {

struct Volume {
    Volume() = default;
    Volume(int nx, int ny, int nz, int channels);
    int nx = 0, ny = 0, nz = 0, channels = 0;
    std::vector<float> data;  // x fastest, then y, then z; channels interleaved
    Vec3 origin{0, 0, 0}, voxel{1, 1, 1};
    ColorSpace colorspace = ColorSpace::raw;
    float* at(int x, int y, int z) { return data.data() + index(x, y, z); }
    const float* at(int x, int y, int z) const { return data.data() + index(x, y, z); }
    std::size_t index(int x, int y, int z) const {
        return ((std::size_t(z) * ny + y) * nx + x) * std::size_t(channels);
    }
    Image slice(int z, DataType type) const;  // one z slice as an image
};

// Grid name "" = "density" for 1 channel, "Cd" for 3; 1 or 3 channels only.
void write_vdb(const std::string& path, const Volume& v, const std::string& grid = "");
Volume read_vdb(const std::string& path);  // first grid, through OpenImageIO

// `pattern` holds one printf %d (e.g. "slice_%03d.png"); returns the files written.
std::vector<std::string> write_slices(const std::string& pattern, const Volume& v, DataType type,
                                      const WriteOptions& opt = {});
std::string slice_path(const std::string& pattern, int z);  // throws UsageError if no single %d

}  // namespace parvo
