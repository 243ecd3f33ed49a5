// What the plugin's sources share (lib/oiio/; see lib/src/oiio_plugin.h).
#pragma once
#include "../io/src/io_internal.h"
#include "../io/src/oiio_plugin.h"

#include <OpenImageIO/typedesc.h>

namespace parvo::detail {

OIIO::TypeDesc oiio_type(DataType t);

std::string format_for_extension(const std::string& ext);
ImageInfo probe_oiio(const std::string& path, const std::string& shown, const std::string& format,
                     const ReadOptions& opt);
Image read_oiio(const std::string& path, const std::string& shown, const std::string& format, const ReadOptions& opt);
void write_oiio_unguarded(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt);
void write_mip_oiio(const std::string& file, const std::string& shown, const std::vector<const Image*>& levels,
                    bool first_is_level0, Rounding rounding, const Attributes& attrs, const std::string& avg,
                    const TiledOptions& o);
void write_vdb_file(const std::string& file, const std::string& shown, const Volume& v, const std::string& grid_name);
Volume read_vdb_oiio(const std::string& path);

}  // namespace parvo::detail
