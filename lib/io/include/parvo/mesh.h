// parvo/mesh.h — triangle meshes with texture coordinates, read from Wavefront OBJ. (layer: io)
//
//   parvo::Mesh m = parvo::read_obj("vase.obj");   // polygons triangulated, UVs required
//   for (const auto& t : m.triangles) { m.positions[t.p[0]]; m.uvs[t.uv[0]]; }
//
// UVs are as in the file (OBJ's v points up); bakes flip v to image rows. Faces without
// texture coordinates are skipped and counted in `faces_without_uv`; a file where no face has
// them is an Error. Materials are ignored.
#pragma once
#include <parvo/vec.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace parvo {

struct Mesh {
    struct Triangle {
        int p[3] = {0, 0, 0};   // indices into positions
        int uv[3] = {0, 0, 0};  // indices into uvs
    };
    std::vector<Vec3> positions;
    std::vector<std::array<double, 2>> uvs;
    std::vector<Triangle> triangles;
    std::size_t faces_without_uv = 0;
    std::string path;  // the file read, for messages about the mesh
};

Mesh read_obj(const std::string& path);  // implemented in io_obj.cpp (tinyobjloader)

}  // namespace parvo
