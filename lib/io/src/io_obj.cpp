// Wavefront OBJ reading (tinyobjloader): positions, texture coordinates, triangles.
#include <parvo/error.h>
#include <parvo/mesh.h>

#include <tiny_obj_loader.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace parvo {

Mesh read_obj(const std::string& path) {
    {
        std::ifstream probe(path);
        if (!probe) throw Error(path, std::strerror(errno));
    }
    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.vertex_color = false;
    cfg.mtl_search_path = "";  // materials are not used
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, cfg)) {
        std::string e = reader.Error();
        while (!e.empty() && (e.back() == '\n' || e.back() == '\r')) e.pop_back();
        throw Error(path, e.empty() ? "not a readable OBJ file" : e);
    }
    const auto& at = reader.GetAttrib();
    Mesh m;
    m.path = path;
    m.positions.reserve(at.vertices.size() / 3);
    for (std::size_t i = 0; i + 2 < at.vertices.size(); i += 3)
        m.positions.push_back({at.vertices[i], at.vertices[i + 1], at.vertices[i + 2]});
    m.uvs.reserve(at.texcoords.size() / 2);
    for (std::size_t i = 0; i + 1 < at.texcoords.size(); i += 2) m.uvs.push_back({at.texcoords[i], at.texcoords[i + 1]});
    for (const auto& shape : reader.GetShapes()) {
        std::size_t off = 0;
        for (const unsigned char fv : shape.mesh.num_face_vertices) {
            Mesh::Triangle t;
            bool ok = fv == 3;
            for (int k = 0; k < 3 && ok; ++k) {
                const auto& idx = shape.mesh.indices[off + std::size_t(k)];
                ok = idx.vertex_index >= 0 && idx.texcoord_index >= 0 &&
                     std::size_t(idx.vertex_index) < m.positions.size() && std::size_t(idx.texcoord_index) < m.uvs.size();
                t.p[k] = idx.vertex_index, t.uv[k] = idx.texcoord_index;
            }
            if (ok) m.triangles.push_back(t);
            else ++m.faces_without_uv;
            off += fv;
        }
    }
    if (m.triangles.empty())
        throw Error(path, m.faces_without_uv ? "no face has texture coordinates (vt): a UV layout is needed"
                                            : "has no faces");
    return m;
}

}  // namespace parvo
