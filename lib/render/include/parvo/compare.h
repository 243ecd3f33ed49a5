// parvo/compare.h — every sampling method against the reference: time, throughput, error, popping.
// (layer: render)
//
//   parvo::CompareOptions co;  co.methods = {Method::nearest, Method::trilinear, Method::ewa};
//   parvo::Comparison c = parvo::compare_methods(scene_opts, 512, 384, {&tex}, co);
//   c.methods[k].error.rmse ...;  parvo::to_json(c) (parvo/json.h) for reports
//
// Error: RMSE, PSNR (peak 1), max and mean |difference| in linear RGB against the reference,
// over the judged pixels — those the surface covers fully (silhouettes are geometry aliasing,
// not texture filtering). The reference is rendered twice with independent samples and
// averaged; `reference_change` is how much it moved when its sample count doubled
// (RMS of (A − B)/2), and `converged` says it moved less than the smallest error it judges.
// Popping: over `sweep_frames` frames with SceneOptions::angle stepped by `sweep_step`, the
// RMS of (frame-to-frame change of the method − that of the reference); `flicker` is the
// method's raw RMS frame-to-frame change.
//
// Solid textures (maps.solid): the reference evaluates the solid at every sample; the methods
// sample `baked` (the solid baked to the shape's UV layout) instead, and `procedural` adds a
// result named "procedural" that evaluates the solid per pixel at the pixel's footprint.
//
// Pitfalls: render times are wall-clock with every TBB thread (see `threads`); run with one
// thread for per-thread throughput. lookups_per_s times a pass of lookups alone.
#pragma once
#include <parvo/render.h>

#include <functional>
#include <string>
#include <vector>

namespace parvo {

struct CompareOptions {
    std::vector<Method> methods{Method::nearest, Method::trilinear, Method::ewa};
    SampleOptions sample;        // LOD, max_aniso, ewa_alpha for every method
    ReferenceOptions reference;  // rendered with seed and seed + 1
    int repeat = 3;              // timings: median of this many runs
    int sweep_frames = 4;        // popping frames (< 2: skipped)
    double sweep_step = 0.2;     // degrees between frames
    int sweep_strata = 8;        // reference strata per sweep frame
    std::function<void(const std::string&, double)> progress;  // (stage, fraction), may be empty
    const Texture* displacement = nullptr;  // given to make_scene (every frame)
    const Texture* baked = nullptr;         // with maps.solid: what the methods sample
    bool procedural = false;                // with maps.solid: also the per-pixel solid
};

struct MethodResult {
    Method method = Method::trilinear;
    std::string name;              // the method's name, or "procedural"
    Image image;                   // linear RGB, the first frame
    double render_s = 0;           // rasterize + shade, median
    double lookup_s = 0;           // the colour lookups alone, median
    std::size_t lookups = 0;       // colour lookups per frame
    double lookups_per_s = 0;
    ErrorStats error;
    double popping = 0, flicker = 0;
    double table_s = 0;            // sat methods: building the summed-area table, once per
    std::size_t table_bytes = 0;   // texture (not in render_s, as the MIP levels are not)
};

struct Comparison {
    Image reference;
    int reference_samples = 0;     // per pixel, both renders together
    double reference_change = 0;
    bool converged = false;
    std::size_t judged_pixels = 0;
    double reference_flicker = 0;
    int threads = 1;
    std::vector<MethodResult> methods;
};

Comparison compare_methods(const SceneOptions& so, int width, int height, const Maps& maps,
                           const CompareOptions& co);

// Median seconds of `repeat` runs of the colour lookups over a G-buffer's covered pixels.
double time_lookups(const GBuffer& g, const Texture& t, const SampleOptions& so, int repeat,
                    std::size_t* lookups = nullptr);

}  // namespace parvo
