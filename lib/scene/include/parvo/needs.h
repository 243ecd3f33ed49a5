// parvo/needs.h — what a scene reads of each texture: levels, texel regions, tables, octaves. (layer: scene)
//
//   parvo::SceneFile f = parvo::load_scene_file("scene.json");
//   parvo::SceneNeeds n = parvo::scene_needs(f);     // rasterizes the scene's footprints
//   n.textures[0].finest, .coarsest, .levels[k].x0 ...; n.to_json(); n.summary();
//
// Every covered pixel's derivatives go through the scene's method exactly as sample.cpp does
// (the level formula, bias and clamps, trilinear's second level, the aniso probes, the EWA
// ellipse's bounding box, the bilinear 2×2 support) and mark the texels they read, through the
// wrap modes. A level is needed when any pixel reads it; its region is the bounding box of
// the columns and rows read (a region that wraps over an edge becomes the whole range).
//
// Economy (what texbuild passes to the tools):
//   mkmip --finest F --coarsest C    F = finest level read, C = coarsest level read. Dropping
//     the F finest levels changes no lookup, bit for bit, for every size: the file records F
//     and level 0's size, and the sampler measures λ (and the LOD clamps) in the full chain.
//   bakes: resolution = the base resolution >> F (level F's size), so the bake itself is the
//     finest level (mkmip --full-size records which); octaves = what the bake's grid carries
//     at that size (solid.h Bands).
//   mkmip --region u0,v0,u1,v1    texels of every level outside the uv rectangle read are
//     zeroed (they compress to nearly nothing; no lookup reads them).
//   RIP maps are made only when the method reads them; sat methods read level 0's table
//   (every texel counts), so level 0 stays whole and `sat` says texbuild adds mksat --texture.
//
// Relief: bump and normal maps are replayed like colour maps (the same sampler reads them);
// `matters` says whether they change any pixel at all: the object is lit (a light with
// intensity > 0) and its material has a diffuse or specular term (a texture as the label,
// role replace, ignores normals). Displacement moves vertices at load: read whole, no pixels.
// Solids per pixel: the smallest footprint any of the object's pixels has in the shape's frame
// gives, through SolidSampler::bands (octaves above that footprint's Nyquist are left out),
// the octaves any pixel shows, the highest lattice frequency, and the smallest power-of-two
// bake of the shape's UV layout (width × width/2) whose texels still carry those octaves.
//
// Pitfalls: the analysis needs only the textures' sizes (probe_image), not their texels.
#pragma once
#include <parvo/json.h>
#include <parvo/scene_file.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo {

struct LevelRegion {
    int level = 0, width = 0, height = 0;  // level index in the full chain, its size
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;    // texels [x0, x1) × [y0, y1) read
    std::size_t columns = 0, rows = 0;     // distinct columns and rows read
};

struct TextureNeeds {
    std::string key, source;       // scene key path; file or "bake"
    int width = 0, height = 0;     // level 0 of the full texture
    int chain = 0;                 // levels in the full MIP chain (to 1×1)
    std::size_t pixels = 0, magnified = 0;  // pixels that read it; of those with λ < 0
    int finest = -1, coarsest = -1;         // MIP levels read (-1: none)
    std::vector<LevelRegion> levels;        // each level read, finest first
    bool mip = false, rip = false, sat = false;  // pyramid levels beyond 0 / RIP levels / SAT read
    int rip_u[2] = {-1, -1}, rip_v[2] = {-1, -1};  // RIP levels read along u and v
    bool clamped = false;          // the scene's LOD clamps limit the levels read
    int drop_finest = 0;           // what mkmip --finest gets (F; 0 when nothing is read)
    double footprint_min = 0;      // smallest footprint over its pixels, in level-0 texels
    // The uv rectangle holding every texel read at any level (u0, v0, u1, v1; on a periodic
    // axis the shortest arc, so u0 may be negative); `region_full`: it is the whole texture.
    double region[4] = {0, 0, 1, 1};
    bool region_full = true;
    // Bakes: the resolution that carries level `drop_finest`, and its octaves.
    int bake_resolution = 0, bake_octaves = 0, bake_octaves_full = 0;
    MapSlot slot = MapSlot::color;
    bool matters = true;           // relief: the object is lit (see above); displacement: always
};

struct SolidNeeds {
    std::string key;               // "objects[i].material.solid"
    std::string pattern;
    std::size_t pixels = 0;
    double footprint_min = 0;      // world units in the shape's frame
    int octaves = 0;               // what the finest footprint keeps (solid.h Bands::used)
    int octaves_planned = 0;       // what the solid asks for (auto: everything up to the lattice limit)
    double max_frequency = 0;      // lattice cells per unit of the finest octave kept
    int bake_width = 0;            // UV-layout bake (width × width/2) carrying `octaves`; 0: no layout
};

struct SceneNeeds {
    std::string scene;
    int width = 0, height = 0;
    std::string method;
    std::vector<TextureNeeds> textures;  // as SceneFile::textures
    std::vector<SolidNeeds> solids;      // one per object with a per-pixel solid
    Json to_json() const;
    std::string summary() const;         // a few human-readable lines per texture
};

SceneNeeds scene_needs(const SceneFile& f);

// Octaves a bake of `b` at width×height uses (the finest texel footprint's bands).
int bake_octaves(const BakeSource& b, int width, int height);

// Whether shading normals change the object's pixels (lights, a diffuse or specular term).
bool normals_matter(const SceneFile& f, const SceneObject& o);

}  // namespace parvo
