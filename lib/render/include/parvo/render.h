// parvo/render.h — texrender's engine: G-buffer, shading through a Sampler, the reference. (layer: render)
//
//   parvo::Scene scene = parvo::make_scene(so);
//   parvo::GBuffer g = parvo::rasterize_scene(scene, 640, 480);     // uv, derivatives, normals
//   parvo::Image img = parvo::shade(g, scene, {&tex}, sample_opts);  // linear RGB float
//   parvo::Reference ref = parvo::render_reference(scene, 640, 480, {&tex}, {});
//
// The reference integrates the base texture (level 0, bilinear, in double) and the shading over
// each pixel with strata² stratified samples (a box pixel filter): what a perfect filter of
// the same texture would give. Pixels that the surface covers only partly are marked (hits <
// samples) so comparisons can leave silhouettes, which no texture filter can fix, out.
//
// Bump maps (bumpmap.h's bump_texture) and normal maps move the shading normal through the
// tangent frame dP/du, dP/dv the G-buffer carries; their lookups use the same method and
// footprint as the colour. A solid texture replaces the colour map: evaluated per pixel at the
// shape's object_point, band-limited to the pixel's footprint on the surface (the longer of
// dP/dx, dP/dy); the reference evaluates it with every octave at every sample.
//
// Pitfalls: rendering is multithreaded (oneTBB) and deterministic; timings in RenderStats
// are wall-clock over all threads. Maps must outlive the call.
#pragma once
#include <parvo/bumpmap.h>
#include <parvo/ramp.h>
#include <parvo/metrics.h>
#include <parvo/sample.h>
#include <parvo/scene.h>
#include <parvo/solid.h>

#include <cstddef>
#include <functional>
#include <vector>

namespace parvo {

struct GSample {
    float w = 0;  // 1/W of the nearest surface, 0 = background
    float u = 0, v = 0;
    Derivs d;
    float n[3] = {0, 0, 0}, p[3] = {0, 0, 0};
    float dpdu[3] = {0, 0, 0}, dpdv[3] = {0, 0, 0};  // tangent frame, interpolated
};

struct GBuffer {
    int width = 0, height = 0;
    std::vector<GSample> px;
    const GSample& at(int x, int y) const { return px[std::size_t(y) * width + x]; }
};

// One sample per pixel at (x + sample_x, y + sample_y), nearest surface wins.
GBuffer rasterize_scene(const Scene& s, int width, int height, double sample_x = 0.5, double sample_y = 0.5);

struct Maps {
    const Texture* color = nullptr;      // kd or the label (Material::role)
    const Texture* ks = nullptr;         // first channel scales ks
    const Texture* shininess = nullptr;  // first channel scales the shininess
    const Texture* bump = nullptr;       // bump_texture(): height slopes (Material::bump)
    const NormalMap* normal = nullptr;   // tangent-space normals and their lengths
    const SolidSampler* solid = nullptr; // replaces `color` with a procedural solid texture
    const ColorRamp* ramp = nullptr;     // for `solid`; none: grey
};

// The pixel's footprint on the surface: max(|dP/dx|, |dP/dy|), world units, or in the units of
// the frame `frame` maps into (Scene::untransform: what a solid texture is evaluated with).
double surface_footprint(const GSample& g, const Affine& frame = {});

// A solid baked to the UV layout of a scene's shape (built with unit_v and tiles 1: sphere,
// cylinder or vase; bake.h's surfaces), width × width/2 texels, MIP-mapped with `filter`,
// periodic around and clamped at the ends. The plane has no finite layout: UsageError.
Texture bake_for_scene(const SceneOptions& so, const Solid& solid, int width, const std::optional<ColorRamp>& ramp,
                       Filter filter = Filter::box);

// The shading normal of every pixel (zero for background), for tests of bump and normal maps.
std::vector<Vec3> shading_normals(const GBuffer& g, const Scene& s, const Maps& m, const SampleOptions& so);

struct RenderStats {
    double raster_s = 0, shade_s = 0;
    std::size_t lookups = 0;
};

// Linear RGB float image; every map is sampled with the same options.
Image shade(const GBuffer& g, const Scene& s, const Maps& m, const SampleOptions& so, RenderStats* stats = nullptr);
Image render(const Scene& s, int width, int height, const Maps& m, const SampleOptions& so,
             RenderStats* stats = nullptr);

struct ReferenceOptions {
    int strata = 16;  // strata² samples per pixel
    unsigned seed = 1;
};

struct Reference {
    Image image;             // linear RGB float, box-filtered pixels
    std::vector<int> hits;   // samples per pixel that hit the surface
    int samples = 0;
    bool full(std::size_t i) const { return hits[i] == samples; }
};

Reference render_reference(const Scene& s, int width, int height, const Maps& m, const ReferenceOptions& o,
                           const std::function<void(double)>& progress = {});

// Side by side, left to right, `gap` pixels of `colour` between (all the same height).
Image side_by_side(const std::vector<const Image*>& panels, int gap = 4, Vec3 colour = {1, 1, 1});

// Linear float RGB to 8-bit sRGB for display formats (PNG, JPEG).
Image to_display(const Image& linear);

}  // namespace parvo
