// stream_mip_file: level 0's stored rows → the TIFF writer as they are, and decoded to linear
// float → stream_mip → each level's rows encoded as build_mip encodes them → the TIFF writer.
#include <parvo/color.h>
#include <parvo/pyramid_stream.h>
#include <parvo/texfile.h>
#include <parvo/tiled_stream.h>

#include "texfile_internal.h"

namespace parvo {

namespace {

ImageSpec level_spec(const ImageSpec& src, int w, int h) {  // as build_mip's levels
    ImageSpec s = src;
    s.width = w, s.height = h;
    s.data_window = s.display_window = Window{0, 0, w, h};
    return s;
}

std::vector<ImageSpec> level_specs(const ImageSpec& spec, const PyramidOptions& po) {
    std::vector<ImageSpec> specs{spec};
    const auto sizes = mip_sizes(spec.width, spec.height, po.rounding);
    const std::size_t last = po.coarsest < 0 ? sizes.size() - 1 : std::min(sizes.size() - 1, std::size_t(po.coarsest));
    for (std::size_t k = 1; k <= last; ++k) specs.push_back(level_spec(spec, sizes[k].first, sizes[k].second));
    return specs;
}

DataType level_storage(DataType source, const PyramidOptions& po) { return po.storage ? *po.storage : source; }

}  // namespace

std::string mip_file_stream_blocker(const std::string& path, const ImageSpec& spec, const PyramidOptions& po,
                                    const TextureWriteOptions& o) {
    if (o.layout != Layout::mip) return "a layout other than MIP";
    const std::string ext = file_extension(path);
    if (path == "-" || (ext != "tx" && ext != "tif" && ext != "tiff" && ext != "exr"))
        return "an output other than a .tx/.tif/.exr file";
    if (const std::string b = mip_stream_blocker(po); !b.empty()) return b;
    if (po.finest > 0) return "a partial chain";
    if (ext == "exr" && po.coarsest >= 0) return "an OpenEXR MIP file stopping before 1x1";
    const auto& md = spec.metadata;
    if (auto p = md.find("planarconfig"); p != md.end() && p->second == "separate") return "separate planes";
    if (!md.count("oiio:AverageColor")) return "an average colour measured on the coarsest level";
    return TiledMipStream::blocker(ext == "exr", detail::tiled_options(o));
}

void stream_mip_file(const std::string& path, const ImageSpec& spec, DataType storage, const StoredRows& rows,
                     const PyramidOptions& po, const Wrap& file_wrap, const TextureWriteOptions& o, double max_abs,
                     const LateMetadata& late) {
    if (const std::string b = mip_file_stream_blocker(path, spec, po, o); !b.empty())
        throw UsageError(path + ": " + b + " is not written in bands");
    const DataType st = level_storage(storage, po), first = st != storage && !po.keep_level0 ? st : storage;
    const std::vector<ImageSpec> specs = level_specs(spec, po);
    Pyramid shell;  // what the attributes read: level 0's spec, the wrap, filter and rounding
    ImageSpec one = spec;
    one.width = one.height = 1;
    one.data_window = one.display_window = Window{0, 0, 1, 1};
    shell.levels.emplace_back(one, storage);
    shell.full_width = spec.width, shell.full_height = spec.height;
    shell.filter = po.filter, shell.rounding = po.rounding, shell.wrap = file_wrap;
    const bool exr = file_extension(path) == "exr";
    AtomicOutput out(path, exr ? "exr" : "tx");
    TextureWriteOptions piped = o;
    piped.compression = output_compression(path, exr ? "exr" : "tx", o.compression);
    const TiledOptions t = detail::tiled_options(piped);
    TiledMipStream file(out.path(), path, exr, specs, first, st,
                        exr ? detail::exr_mip_attributes(shell) : detail::tiff_mip_attributes(shell), t, true, po.rounding);
    const int nc = spec.channels;
    stream_mip(
        spec.width, spec.height, nc, po,
        [&](int y0, int n, float* px) {
            ImageSpec s = spec;  // the source's rows y0 .. y0 + n - 1
            s.height = n;
            Image band(s, storage, Uninitialized{});
            rows(y0, band);
            file.rows(0, y0, first == storage ? band : band.converted(first));
            for (int i = 0; i < n; ++i) load_linear_row(band, i, px + std::size_t(i) * spec.width * nc);
        },
        [&](int k, int y0, int n, const float* px) {
            const ImageSpec& s = specs[std::size_t(k)];
            Image band(level_spec(s, s.width, n), st, Uninitialized{});
            for (int i = 0; i < n; ++i) store_encoded_row(band, i, px + std::size_t(i) * s.width * nc);
            file.rows(k, y0, band);
        },
        t.height(), max_abs);
    if (late) {  // the hints, measured as the rows went by
        ImageSpec stamped = spec;
        late(stamped);
        shell.levels[0].spec().metadata = stamped.metadata;
        file.late_attributes(detail::tiff_mip_attributes(shell));
    }
    file.finish();
    out.commit();
}

std::size_t mip_file_stream_bytes(const ImageSpec& spec, DataType storage, const PyramidOptions& po,
                                  const TextureWriteOptions& o, double max_abs) {
    const TiledOptions t = detail::tiled_options(o);
    const int band = t.height();
    return mip_stream_bytes(spec.width, spec.height, spec.channels, po, band, max_abs) +
           TiledMipStream::working_bytes(level_specs(spec, po), level_storage(storage, po), t) +
           std::size_t(spec.width) * spec.channels * std::size_t(band) * 8;  // level 0's band as stored and converted
}

}  // namespace parvo
