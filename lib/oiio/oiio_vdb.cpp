// OpenVDB output (OpenVDB) and input (OpenImageIO's VDB reader, so what we write is what OIIO
// users will see).
#include "oiio_internal.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <openvdb/openvdb.h>

#include <mutex>

namespace parvo {

namespace {

template <class GridT, class Set>
typename GridT::Ptr make_grid(const Volume& v, const std::string& name, Set set) {
    auto grid = GridT::create();
    grid->setName(name);
    auto acc = grid->getAccessor();
    for (int z = 0; z < v.nz; ++z)
        for (int y = 0; y < v.ny; ++y)
            for (int x = 0; x < v.nx; ++x) acc.setValue(openvdb::Coord(x, y, z), set(v.at(x, y, z)));
    // Index (x, y, z) has its centre at origin + (x + ½)·voxel.
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    m.preScale(openvdb::Vec3d(v.voxel.x, v.voxel.y, v.voxel.z));
    m.postTranslate(openvdb::Vec3d(v.origin.x + 0.5 * v.voxel.x, v.origin.y + 0.5 * v.voxel.y,
                                   v.origin.z + 0.5 * v.voxel.z));
    grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
    grid->insertMeta("parvo:colorspace", openvdb::StringMetadata(std::string(to_string(v.colorspace))));
    return grid;
}

}  // namespace

namespace detail {

// Into `file` (a temporary path); messages name `shown`. write_vdb checked the channel count.
void write_vdb_file(const std::string& file, const std::string& shown, const Volume& v, const std::string& grid_name) {
    static std::once_flag init;
    std::call_once(init, [] { openvdb::initialize(); });
    const std::string name = !grid_name.empty() ? grid_name : (v.channels == 1 ? "density" : "Cd");
    openvdb::GridPtrVec grids;
    if (v.channels == 1) {
        auto g = make_grid<openvdb::FloatGrid>(v, name, [](const float* p) { return p[0]; });
        g->setGridClass(openvdb::GRID_FOG_VOLUME);
        grids.push_back(g);
    } else {
        grids.push_back(make_grid<openvdb::Vec3SGrid>(
            v, name, [](const float* p) { return openvdb::Vec3s(p[0], p[1], p[2]); }));
    }
    try {
        openvdb::io::File out(file);
        out.write(grids);
        out.close();
    } catch (const openvdb::Exception& e) {
        throw Error(shown, e.what());
    }
}

Volume read_vdb_oiio(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        const std::string e = OIIO::geterror();
        throw Error(path, e.empty() ? "not an OpenVDB file OpenImageIO can read" : e);
    }
    const OIIO::ImageSpec& s = in->spec();
    if (s.nchannels != 1 && s.nchannels != 3) throw Error(path, "expected a 1- or 3-channel grid");
    // OIIO reports the grid's leaf-rounded bounds as the data window, the active bounds as full.
    const int nx = s.full_width, ny = s.full_height, nz = s.full_depth;
    if (nx < 1 || ny < 1 || nz < 1) throw Error(path, "empty grid");
    std::vector<float> all(std::size_t(s.width) * s.height * s.depth * s.nchannels);
    if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
        throw Error(path, in->geterror());
    Volume v(nx, ny, nz, s.nchannels);
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                const int dx = x + s.full_x - s.x, dy = y + s.full_y - s.y, dz = z + s.full_z - s.z;
                if (dx < 0 || dy < 0 || dz < 0 || dx >= s.width || dy >= s.height || dz >= s.depth) continue;
                const float* src = all.data() + ((std::size_t(dz) * s.height + dy) * s.width + dx) * s.nchannels;
                std::copy(src, src + s.nchannels, v.at(x, y, z));
            }
    float m[16];
    if (s.getattribute("openvdb:indextoworld", OIIO::TypeMatrix44, m)) {
        v.voxel = {m[0], m[5], m[10]};
        v.origin = {m[12] - 0.5 * m[0] + s.full_x * m[0], m[13] - 0.5 * m[5] + s.full_y * m[5],
                    m[14] - 0.5 * m[10] + s.full_z * m[10]};
    }
    const std::string cs = s.get_string_attribute("openvdb:parvo:colorspace");
    if (!cs.empty()) v.colorspace = parse_enum<ColorSpace>(cs);
    return v;
}

}  // namespace detail

}  // namespace parvo
