// parvo/bake.h — baking solid textures to grids: plane slices, UV layouts, volumes. (layer: solid)
//
//   parvo::Surface plane;                                  // z = 0 slice of [0,1]²
//   parvo::Surface vase{.kind = parvo::SurfaceKind::revolution, .profile = {0.3, 0.5, 0.2}};
//   parvo::BakeOptions o;  o.width = o.height = 1024;  o.ramp = parvo::parse_ramp("marble");
//   parvo::BakeReport r;
//   parvo::Image img = parvo::bake_image(solid, vase, o, &r);   // r.octaves_max, r.seconds, ...
//   parvo::Volume vol = parvo::bake_volume(solid, box, o, &r);
//
// Every texel (row 0 at the top) gets the solid texture at the 3D point its UV maps to, at
// the texel's centre, band-limited to the texel's footprint on the surface (the longer of
// its two edges in 3D), so a bake leaves out the octaves its grid cannot hold:
//   plane       P = origin + s·u_axis + t·v_axis            (s, t in [0, 1]; any orientation)
//   sphere      longitude s·360° around +Y, t = 0 at the north pole (+Y) to 1 at the south
//   cylinder    angle s·360° around +Y, height from +h/2 (t = 0) to −h/2 (t = 1), radius r
//   revolution  like cylinder with radius = profile(t), Catmull-Rom through equally spaced radii
//   mesh        the triangle covering the texel in the mesh's UV layout (OBJ v flipped to rows);
//               texels within `padding` of a UV island take the nearest triangle's closest
//               point; others stay 0 with alpha 0 (mesh bakes carry an alpha channel)
// Tileable bakes (plane with axis-aligned edges, or any volume) make the texture periodic
// with the grid's extent, so the image repeats seamlessly.
//
// Values: scalar patterns give one channel "Y" (raw data); with a ramp, RGB. Integer
// outputs hold display (sRGB-encoded) ramp colours; float/half outputs linear light.
#pragma once
#include <parvo/image.h>
#include <parvo/mesh.h>
#include <parvo/ramp.h>
#include <parvo/metrics.h>
#include <parvo/solid.h>
#include <parvo/volume.h>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace parvo {

enum class SurfaceKind { plane, sphere, cylinder, revolution, mesh };
template <> struct EnumNames<SurfaceKind> {
    static constexpr std::string_view what = "surface";
    static constexpr std::pair<SurfaceKind, std::string_view> names[] = {
        {SurfaceKind::plane, "plane"}, {SurfaceKind::sphere, "sphere"}, {SurfaceKind::cylinder, "cylinder"},
        {SurfaceKind::revolution, "revolution"}, {SurfaceKind::mesh, "mesh"}};
};

struct Surface {
    SurfaceKind kind = SurfaceKind::plane;
    Vec3 origin{0, 0, 0}, u_axis{1, 0, 0}, v_axis{0, 1, 0};  // plane
    Vec3 center{0, 0, 0};                                    // sphere, cylinder, revolution
    double radius = 0.5, height = 1.0;
    std::vector<double> profile;                             // revolution radii, top to bottom
    const Mesh* mesh = nullptr;
    int padding = 2;                                         // mesh: texels around UV islands
};

// An axis-aligned box sampled at nx×ny×nz voxel centres.
struct Box {
    Vec3 origin{0, 0, 0}, size{1, 1, 1};
    int nx = 64, ny = 64, nz = 64;
};

struct BakeOptions {
    int width = 512, height = 512;
    std::optional<ColorRamp> ramp;    // none: one scalar channel
    DataType type = DataType::uint8;  // of the returned image (volumes are float)
    bool tileable = false;
    int reference_samples = 4096;     // texels checked against SolidSampler::reference
    // Only rows [row0, row0 + rows) of the width × height grid (rows 0: all): a strip of the
    // larger bake, texel for texel the same values.
    int row0 = 0, rows = 0;
    std::function<void(double)> progress;  // fraction done; called from one thread at a time
};

struct BakeReport {
    Bands bands;                 // at the finest footprint of the bake
    int octaves_min = 0, octaves_max = 0;  // used octaves over all texels
    double footprint_min = 0, footprint_max = 0;
    std::size_t samples = 0;     // texels evaluated
    double seconds = 0, samples_per_s = 0;
    double coverage = 1;         // mesh: fraction of texels covered (padding included)
    ErrorStats error;            // fast path vs. double reference on reference_samples texels
};

// 3D position and footprint of every texel of one row; covered[i] = 0 outside a mesh's UVs.
// For tools that evaluate something else per texel; bake_image uses it.
class SurfaceMap {
public:
    SurfaceMap(const Surface& s, int width, int height);  // throws UsageError on bad geometry
    void row(int y, double* px, double* py, double* pz, double* footprint, unsigned char* covered) const;
    int width() const { return w_; }
    int height() const { return h_; }
    ~SurfaceMap();
    SurfaceMap(const SurfaceMap&) = delete;
    SurfaceMap& operator=(const SurfaceMap&) = delete;

private:
    Surface s_;
    int w_, h_;
    struct MeshIndex;
    std::unique_ptr<MeshIndex> mesh_;
};

Image bake_image(const Solid& solid, const Surface& surface, const BakeOptions& opt, BakeReport* report = nullptr);
Volume bake_volume(const Solid& solid, const Box& box, const BakeOptions& opt, BakeReport* report = nullptr);

// A revolution profile at t in [0, 1]: Catmull-Rom through equally spaced radii (reflected
// ends), radius (clamped ≥ 0) and d radius / dt. Shared with the scene's vase.
void revolution_profile(const std::vector<double>& radii, double t, double& radius, double& slope);

// The tile a tileable bake uses (throws UsageError when the plane is not axis-aligned).
Tile bake_tile(const Surface& plane);
Tile bake_tile(const Box& box);

}  // namespace parvo
