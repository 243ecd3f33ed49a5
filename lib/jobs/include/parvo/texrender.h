// parvo/texrender.h — the texrender job: render a seed scene or a scene file, compare sampling
// methods against a supersampled reference, write the pictures and tables. (layer: jobs)
//
//   parvo::TexrenderOptions o;  o.output = "side.png";  o.maps.texture = "bricks.tx";
//   o.compare = {parvo::Method::trilinear, parvo::Method::ewa};
//   parvo::JobResult r = parvo::run_texrender(o);   // r.report: per method time, RMSE, popping
//
// The seed scene (no scene_file) is one object of SceneOptions whose maps are files given
// here; they become a one-object scene (scene_file.h: one_object_scene) and load exactly as a
// scene file's maps do. With a scene file, only output, reference, cmp.reference, fix_nan,
// max_memory and the colour settings apply; the file sets the rest.
// What is rendered: the reference alone (`reference`); else, with `compare` (or `procedural`)
// or `measure`, compare_methods over the methods (side by side in one picture, timed and
// measured); else `method` alone. Display formats (PNG, JPEG, ...) get 8-bit sRGB; EXR, HDR
// and TIFF linear float; with `display`, display formats get the config's display and view of
// the render, taken as its scene_linear role.
// Warnings: nonfinite (texels of a MIP file read as 0).
// Pitfalls: a baked solid needs a curved shape (the plane has no bake layout); the
// supersampled reference of a scene file needs a one-object scene (UsageError otherwise).
#pragma once
#include <parvo/compare.h>
#include <parvo/io.h>
#include <parvo/job.h>
#include <parvo/ocio.h>
#include <parvo/repair.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace parvo {

struct TexrenderMaps {  // the seed scene's maps, as files; empty: none
    std::string texture;  // the colour map; empty and no solid: the built-in bricks
    std::string ks, shininess, bump, normal, displace;
    std::string sat;  // the colour texture's summed-area table (mksat texture values)
};

struct TexrenderOptions {
    std::string output;
    std::string scene_file;  // a scene file instead of the seed scene
    // The seed scene.
    SceneOptions scene;
    int width = 512, height = 384;
    TexrenderMaps maps;
    int brick_size = 512;
    std::optional<Wrap> wrap;  // none: each file's own wrap modes
    Filter filter = Filter::box;  // pyramids of plain images (and bakes)
    NormalConvention convention = NormalConvention::gl;
    std::optional<Solid> solid;    // a solid texture instead of the colour map
    std::string ramp = "marble";   // its colour ramp ("none": grey)
    bool bake = false;             // render the solid through its bake
    int bake_size = 1024;
    // What is rendered and measured.
    Method method = Method::trilinear;
    std::vector<Method> compare;  // methods side by side; empty: `method` alone
    bool procedural = false;      // with a solid: the per-pixel solid among the compared
    bool reference = false;       // the supersampled reference alone
    bool measure = false;         // measure even a single method (for the report)
    SampleOptions sample;
    CompareOptions cmp;           // reference, sweep and repeat settings (methods: from above)
    std::string markdown, csv, plot, each, save_reference;  // extra outputs; empty: none
    // The colour maps' values: a built-in space overriding the files', or an OpenColorIO space
    // converted into the config's scene_linear at load (data maps are never converted).
    std::optional<ColorSpace> texture_colorspace;
    ColorConversion texture_color;
    ColorDisplay display;  // display formats through a config's display/view (the render is its scene_linear)
    // Reading.
    FixNan fix_nan = FixNan::none;  // plain images and height maps
    std::size_t max_memory = default_memory_cap();
    std::function<void(double)> progress;  // fraction rendered; may be empty
};

JobResult run_texrender(const TexrenderOptions& o);

// The built-in brick texture as an image file (what scene files and asset builds can name).
void write_bricks(const std::string& path, int size);

}  // namespace parvo
