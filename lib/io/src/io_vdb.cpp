// OpenVDB files: written with OpenVDB and read with OpenImageIO's VDB reader (so what we write is
// what OIIO users see), both in the plugin (oiio_plugin.h); the atomic output is ours.
#include <parvo/volume.h>

#include "oiio_plugin.h"

#include <fmt/format.h>

namespace parvo {

void write_vdb(const std::string& path, const Volume& v, const std::string& grid_name) {
    if (v.channels != 1 && v.channels != 3)
        throw Error(path, fmt::format("OpenVDB output takes 1 or 3 channels, not {}", v.channels));
    AtomicOutput out(path, "vdb");
    detail::oiio(path, "writing OpenVDB").write_vdb(out.path(), path, v, grid_name);
    out.commit();
}

Volume read_vdb(const std::string& path) { return detail::oiio(path, "reading OpenVDB").read_vdb(path); }

}  // namespace parvo
