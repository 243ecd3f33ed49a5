// RIP-mapped OpenEXR (RIPMAP_LEVELS) through OpenEXR itself: OIIO writes no RIP maps.
#include <parvo/texfile.h>

#include "io_internal.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledInputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <fmt/format.h>
#include <tbb/info.h>

namespace parvo {

namespace {

Imf::Compression exr_compression(const std::string& name) {
    if (name.empty() || name == "zip") return Imf::ZIP_COMPRESSION;
    if (name == "none") return Imf::NO_COMPRESSION;
    if (name == "zips") return Imf::ZIPS_COMPRESSION;
    if (name == "piz") return Imf::PIZ_COMPRESSION;
    if (name == "rle") return Imf::RLE_COMPRESSION;
    if (name == "pxr24") return Imf::PXR24_COMPRESSION;
    if (name == "b44") return Imf::B44_COMPRESSION;
    if (name == "dwaa") return Imf::DWAA_COMPRESSION;
    if (name == "dwab") return Imf::DWAB_COMPRESSION;
    throw UsageError("EXR compression '" + name + "' is not one of: none, zip, zips, piz, rle, pxr24, b44, dwaa, dwab");
}

}  // namespace

void write_rip(const std::string& path, const RipMap& r, const TextureWriteOptions& o) {
    const Image& l0 = r.at(0, 0);
    const ImageSpec& s = l0.spec();
    const DataType type = o.type ? *o.type : s.original_type;
    const Imf::PixelType pt = type == DataType::float32 || type == DataType::float64 || type == DataType::uint32
                                  ? Imf::FLOAT : Imf::HALF;
    AtomicOutput out(path, "exr");
    const std::string shown = path == "-" ? "<stdout>" : path;
    try {
        Imf::setGlobalThreadCount(tbb::info::default_concurrency());
        Imf::Header h(l0.width(), l0.height());
        h.setTileDescription(Imf::TileDescription(o.tile, o.tile, Imf::RIPMAP_LEVELS,
                                                  r.rounding == Rounding::down ? Imf::ROUND_DOWN : Imf::ROUND_UP));
        h.compression() = exr_compression(o.compression);
        for (const auto& n : s.channel_names) h.channels().insert(n, Imf::Channel(pt));
        h.insert("wrapmodes", Imf::StringAttribute(to_string(r.wrap)));
        h.insert("textureformat", Imf::StringAttribute("Plain Texture"));
        h.insert("parvo:rounding", Imf::StringAttribute(std::string(to_string(r.rounding))));
        Imf::TiledOutputFile file(out.path().c_str(), h);
        if (file.numXLevels() != r.nx || file.numYLevels() != r.ny)
            throw Error(shown, fmt::format("RIP level count {}x{} does not match OpenEXR's {}x{}", r.nx, r.ny,
                                           file.numXLevels(), file.numYLevels()));
        const int nc = l0.channels();
        for (int ly = 0; ly < r.ny; ++ly)
            for (int lx = 0; lx < r.nx; ++lx) {
                const Image& lv = r.at(lx, ly);
                const Image f = lv.storage() == DataType::float32 ? Image() : lv.converted(DataType::float32);
                const Image& src = lv.storage() == DataType::float32 ? lv : f;
                Imf::FrameBuffer fb;
                const std::size_t xs = sizeof(float) * nc, ys = xs * src.width();
                for (int c = 0; c < nc; ++c)
                    fb.insert(s.channel_names[c],
                              Imf::Slice(Imf::FLOAT, (char*)(src.row<float>(0) + c), xs, ys));
                file.setFrameBuffer(fb);
                file.writeTiles(0, file.numXTiles(lx) - 1, 0, file.numYTiles(ly) - 1, lx, ly);
            }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(shown, e.what());
    }
    out.commit();
}

RipMap read_rip(const std::string& path, const ReadOptions& ro) {
    probe_image(path, ro);  // the guarded checks (existence, malformed EXR, memory cap)
    RipMap r;
    try {
        Imf::TiledInputFile file(path.c_str());
        if (file.header().tileDescription().mode != Imf::RIPMAP_LEVELS) throw Error(path, "not a RIP-mapped OpenEXR file");
        r.rounding = file.header().tileDescription().roundingMode == Imf::ROUND_UP ? Rounding::up : Rounding::down;
        if (auto* w = file.header().findTypedAttribute<Imf::StringAttribute>("wrapmodes")) r.wrap = parse_wrap(w->value());
        r.nx = file.numXLevels();
        r.ny = file.numYLevels();
        std::vector<std::string> names;
        for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
            names.push_back(it.name());
        const int nc = int(names.size());
        for (int ly = 0; ly < r.ny; ++ly)
            for (int lx = 0; lx < r.nx; ++lx) {
                Image lv(file.levelWidth(lx), file.levelHeight(ly), nc, DataType::float32);
                lv.spec().channel_names = names;
                lv.spec().alpha_channel = -1;
                for (int c = 0; c < nc; ++c)
                    if (names[c] == "A") lv.spec().alpha_channel = c;
                lv.spec().alpha_premultiplied = true;
                const std::size_t xs = sizeof(float) * nc, ys = xs * lv.width();
                Imf::FrameBuffer fb;
                for (int c = 0; c < nc; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(lv.row<float>(0) + c), xs, ys));
                file.setFrameBuffer(fb);
                file.readTiles(0, file.numXTiles(lx) - 1, 0, file.numYTiles(ly) - 1, lx, ly);
                r.levels.push_back(std::move(lv));
            }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(path, e.what());
    }
    return r;
}

}  // namespace parvo
