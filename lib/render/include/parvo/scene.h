// parvo/scene.h — the seed scenes: a tilted plane, a sphere, a cylinder, a vase; the bricks. (layer: render)
//
//   parvo::SceneOptions so;  so.shape = parvo::Shape::plane;  so.angle = 80;
//   parvo::Scene scene = parvo::make_scene(so);
//   parvo::Image bricks = parvo::brick_texture({});       // 512², periodic, linear RGB
//
// World: y up; the default camera sits at the origin looking along +z with a 60° vertical
// field of view. Each shape is centred `distance` in front of the camera.
//   plane     starts facing the camera (angle 0) and tilts back about its horizontal axis
//             towards the horizon; 90° is edge-on. Long enough to reach the horizon.
//   sphere    radius 1, rotated by `angle` about the vertical axis.
//   cylinder  radius 1, height 3, open, rotated by `angle` about the vertical axis.
//   vase      a surface of revolution, height 3, radius r(t) through `profile` (top to bottom,
//             Catmull-Rom as bake.h's revolution), open, rotated like the cylinder.
// `tiles`: texture repeats per world unit (plane) or around the circumference (sphere, cylinder).
// v runs down the shape over tiles·(height / circumference) (sphere: tiles/2) so texels stay
// square; `unit_v` makes it run over [0, tiles] instead: bake.h's UV layouts, with tiles = 1.
// Vertices carry dP/du, dP/dv from the parameterization (the tangent frame for bump maps).
// object_point() gives the point in the shape's own frame (bake.h's axes), for solid textures
// that stick to the shape as it turns.
//
// Pitfalls: angle near 90 makes the plane a sliver with derivatives → ∞ (what the degenerate
// tests want). The brick texture tiles seamlessly only with periodic wrap.
#pragma once
#include <parvo/image.h>
#include <parvo/raster.h>
#include <parvo/shade.h>

#include <array>
#include <vector>

namespace parvo {

enum class Shape { plane, sphere, cylinder, vase };
template <> struct EnumNames<Shape> {
    static constexpr std::string_view what = "scene";
    static constexpr std::pair<Shape, std::string_view> names[] = {
        {Shape::plane, "plane"}, {Shape::sphere, "sphere"}, {Shape::cylinder, "cylinder"}, {Shape::vase, "vase"}};
};

struct Camera {
    Vec3 eye{0, 0, 0}, target{0, 0, 1}, up{0, 1, 0};
    double fov = 60;     // vertical, degrees
    double near = 1e-3;  // clip plane distance
};

struct SceneOptions {
    Shape shape = Shape::plane;
    double angle = 80;     // degrees
    double distance = 3;   // camera to the shape's centre
    double tiles = 1;      // texture repeats (see above)
    int segments = 96;     // sphere/cylinder/vase tessellation around (sphere, vase: half as many rings)
    bool unit_v = false;   // v over [0, tiles] from top to bottom (see above)
    std::vector<double> profile{0.45, 0.75, 0.95, 0.8, 0.5, 0.42, 0.6};  // vase radii, top to bottom
    Camera camera;
    std::vector<Light> lights = {Light{}};
    Vec3 ambient{1, 1, 1};  // Ia
    Vec3 background{0.02, 0.02, 0.03};
    Material material;
    DisplaceOptions displace;  // used when make_scene gets a displacement map
};

struct MeshVertex {
    Vec3 p, n;
    double u = 0, v = 0;
    Vec3 dpdu, dpdv;  // tangents of the parameterization (0 at a pole)
};

// An affine map p ↦ (row[0]·p, row[1]·p, row[2]·p) + offset (identity by default).
struct Affine {
    Vec3 row[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3 offset;
    Vec3 linear(const Vec3& v) const { return {dot(row[0], v), dot(row[1], v), dot(row[2], v)}; }
    Vec3 operator()(const Vec3& p) const { return linear(p) + offset; }
};

struct Scene {
    std::vector<MeshVertex> vertices;
    std::vector<std::array<int, 3>> triangles;
    Camera camera;
    std::vector<Light> lights;
    Vec3 ambient, background;
    Material material;
    Shape shape = Shape::plane;
    Vec3 center;       // of the shape
    double turn = 0;   // radians about the vertical axis through center (revolved shapes)
    Affine untransform;  // world → the shape as make_scene placed it (a scene file's transform undone)
};

class Texture;
// With `displacement` (bumpmap.h's bump_texture), revolved shapes are tessellated with
// o.displace.tessellation segments and their vertices moved (bumpmap.h, displace).
Scene make_scene(const SceneOptions& o, const Texture* displacement = nullptr);

// Clip-space vertex for the rasterizer: a[0..1] = uv, a[2..4] = normal, a[5..7] = position.
ClipVertex to_clip(const Camera& c, double aspect, const MeshVertex& v);

// A world point in the shape's frame: untransformed, centred, un-turned; revolved shapes in
// bake.h's axes (longitude u·360° from +x towards +z); the plane only centred.
Vec3 object_point(const Scene& s, const Vec3& p);

struct BrickOptions {
    int size = 512;           // square texture
    int rows = 8, columns = 4;  // bricks per tile (running bond: odd rows offset by half a brick)
    double mortar = 1.0 / 32;  // joint width as a fraction of the brick height: thin
    Vec3 brick{0.45, 0.11, 0.06}, mortar_colour{0.75, 0.74, 0.70};  // linear RGB
    double variation = 0.25;  // per-brick brightness spread
    unsigned seed = 1;
};
// Linear float RGB, each texel the exact-ish (4×4 supersampled) area mix; wrapmodes periodic.
Image brick_texture(const BrickOptions& o);

}  // namespace parvo
