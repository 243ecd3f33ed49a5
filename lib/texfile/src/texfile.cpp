// Pyramid files: MIP and RIP EXR, MIP TIFF (io's tiled writers), other tiled formats through
// the OIIO plugin, the Williams layout and one image per level.
#include <parvo/texfile.h>
#include <parvo/tiled.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace parvo {

Layout layout_for_path(const std::string& path) {
    return path.find("%d") != std::string::npos ? Layout::levels : Layout::mip;
}

namespace {

std::string average_color(const Image& coarsest) {
    std::string s;
    std::vector<double> sum(coarsest.channels(), 0.0), row(std::size_t(coarsest.width()) * coarsest.channels());
    for (int y = 0; y < coarsest.height(); ++y) {
        coarsest.get_row(y, row.data());
        for (std::size_t i = 0; i < row.size(); ++i) sum[i % coarsest.channels()] += row[i];
    }
    for (double v : sum) {
        if (!s.empty()) s += ',';
        s += fmt::format("{:g}", v / (double(coarsest.width()) * coarsest.height()));
    }
    return s;
}

// maketx's hints, in the order it appends them to a TIFF's ImageDescription.
constexpr const char* kHints[] = {"oiio:SHA-1", "oiio:ConstantColor", "oiio:AverageColor"};

// The string attributes of every level: the source's metadata, then what maketx records. The
// hints (kHints) stay attributes here; write_mip_file moves them where the format keeps them.
std::map<std::string, std::string> mip_attributes(const Pyramid& p) {
    std::map<std::string, std::string> a = p.levels[0].spec().metadata;
    if (!a.count("textureformat")) a["textureformat"] = "Plain Texture";  // or what the job said
    a["wrapmodes"] = to_string(p.wrap);
    a["parvo:filter"] = std::string(to_string(p.filter));
    a["parvo:rounding"] = std::string(to_string(p.rounding));
    if (!a.count("oiio:AverageColor")) a["oiio:AverageColor"] = average_color(p.levels.back());
    a.erase("parvo:first_level"), a.erase("parvo:full_size");  // the source's place is not ours
    if (p.first_level > 0 && p.full_width > 0) {
        a["parvo:first_level"] = std::to_string(p.first_level);
        a["parvo:full_size"] = fmt::format("{}x{}", p.full_width, p.full_height);
    }
    return a;
}

// Formats without arbitrary metadata (TIFF) keep the hints and parvo's place in the chain as
// ImageDescription words, as maketx writes them (OIIO's reader turns them back into attributes).
Attributes described(Attributes a, const Pyramid& p) {
    std::string desc;
    for (const char* k : kHints)
        if (auto it = a.find(k); it != a.end()) desc += fmt::format("{}{}={}", desc.empty() ? "" : " ", k, it->second);
    if (p.first_level > 0 && p.full_width > 0)
        desc += fmt::format(" parvo:first_level={} parvo:full_size={}x{}", p.first_level, p.full_width, p.full_height);
    if (auto k = a.find("parvo:build_key"); k != a.end()) desc += (desc.empty() ? "" : " ") + ("parvo:build_key=" + k->second);
    a["ImageDescription"] = desc;
    return a;
}

// What parvo's TIFF writer gets: the description, no attribute TIFF has no tag for.
Attributes tiff_attributes(const Attributes& attrs, const Pyramid& p) {
    Attributes a = described(attrs, p);
    for (const char* k : kHints) a.erase(k);
    a.erase("parvo:filter");  // as OIIO's TIFF writer: no tag for them
    a.erase("parvo:rounding");
    a.erase("parvo:colorspace");  // TIFF holds no colour space name (Exif: sRGB or not)
    a["oiio:ColorSpace"] = p.levels[0].spec().colorspace == ColorSpace::srgb ? "sRGB" : "Linear";
    if (a.count("PixarTextureFormat")) {  // PRMan's metadata: no Exif directory (maketx's tiff:write_exif 0)
        a.erase("oiio:ColorSpace");
        std::erase_if(a, [](const auto& kv) { return kv.first.rfind("Exif:", 0) == 0; });
    }
    return a;
}

// `key` from the attribute, else from the description's "key=value" words.
std::string place_value(const Attributes& md, const std::string& key) {
    if (auto it = md.find(key); it != md.end()) return it->second;
    auto d = md.find("ImageDescription");
    if (d == md.end()) return "";
    const std::size_t at = d->second.find(key + "=");
    if (at == std::string::npos) return "";
    const std::size_t from = at + key.size() + 1;
    return d->second.substr(from, d->second.find(' ', from) - from);
}

// The pyramid's place in the full chain from its metadata; a place its levels contradict is an error.
void read_place(const std::string& path, const Attributes& md, Pyramid& p) {
    const std::string first = place_value(md, "parvo:first_level"), full = place_value(md, "parvo:full_size");
    const int w = p.levels[0].width(), h = p.levels[0].height();
    p.full_width = w, p.full_height = h;
    if (first.empty() || first == "0") return;
    int f = -1, fw = 0, fh = 0;
    auto is_level = [&](Rounding r) { return level_size(fw, f, r) == w && level_size(fh, f, r) == h; };
    // Either rounding: TIFF does not record which one made the levels.
    if (std::sscanf(first.c_str(), "%d", &f) != 1 || std::sscanf(full.c_str(), "%dx%d", &fw, &fh) != 2 || f < 1 ||
        f > 30 || fw < 1 || fh < 1 || !(is_level(p.rounding) || is_level(Rounding::up) || is_level(Rounding::down)))
        throw Error(path, fmt::format("parvo:first_level '{}' and parvo:full_size '{}' do not describe its {}x{} level 0",
                                      first, full, w, h));
    p.first_level = f, p.full_width = fw, p.full_height = fh;
}

TiledOptions tiled(const TextureWriteOptions& o) {
    TiledOptions t;
    t.type = o.type;
    t.compression = o.compression.empty() ? "zip" : o.compression;  // parvo's writers and OIIO's alike
    t.tile = o.tile, t.tile_h = o.tile_h;
    return t;
}

// What parvo's OpenEXR writer gets: OIIO's own "oiio:" bookkeeping stays out, but for maketx's
// hints and a lat-long map's sampling.
Attributes exr_attributes(const Attributes& attrs, const Pyramid& p) {
    auto kept = [](const std::string& k) {
        return k.rfind("oiio:", 0) != 0 || std::find(std::begin(kHints), std::end(kHints), k) != std::end(kHints) ||
               k == "oiio:sampleborder" || k == "oiio:updirection";
    };
    Attributes exr_attrs;
    for (const auto& [k, v] : attrs)
        if (kept(k) && k != "planarconfig") exr_attrs[k] = v;
    exr_attrs["parvo:first_level"] = std::to_string(p.first_level);
    if (const auto cs = attrs.find("parvo:colorspace"); cs != attrs.end()) exr_attrs["oiio:ColorSpace"] = cs->second;
    return exr_attrs;
}

void write_mip_file(const std::string& file, const std::string& shown, const Pyramid& p, const TextureWriteOptions& o) {
    const auto attrs = mip_attributes(p);
    std::vector<const Image*> levels;
    for (const Image& lv : p.levels) levels.push_back(&lv);
    const std::string ext = file_extension(file);
    // libtiff directly, no OIIO to load; PRMan's separate planes too ("planarconfig" in attrs).
    if (ext == "tx" || ext == "tif" || ext == "tiff")
        return write_tiled_tiff(file, shown, levels, tiff_attributes(attrs, p), tiled(o), p.first_level == 0);
    if (ext != "exr")  // (OIIO's writer keeps the Exif directory out when PixarTextureFormat is there)
        return write_tiled_oiio(file, shown, levels, p.first_level == 0, p.rounding, described(attrs, p),
                                attrs.at("oiio:AverageColor"), tiled(o));
    const Attributes exr_attrs = exr_attributes(attrs, p);
    const int n = int(p.levels.size());
    const auto chain = mip_sizes(p.levels[0].width(), p.levels[0].height(), p.rounding);
    if (n != int(chain.size()))
        throw UsageError(shown + ": an OpenEXR MIP file holds every level down to 1x1; for a partial chain "
                                 "write .tx/.tif or one file per level",
                         Remedy::partial_chain);
    write_tiled_exr(file, shown, levels, n, n, false, p.rounding, exr_attrs, tiled(o));
}

std::string level_path(const std::string& pattern, int level) {
    const auto at = pattern.find("%d");
    return pattern.substr(0, at) + std::to_string(level) + pattern.substr(at + 2);
}

}  // namespace

Image williams_pack(const Pyramid& p) {
    const Image& l0 = p.levels.at(0);
    if (l0.channels() < 3) throw UsageError("the Williams layout holds RGB: the image has " + std::to_string(l0.channels()) +
                                            " channel(s)");
    // Each level's 2w×2h block starts where the previous one's colour quadrants end; once one
    // side reaches 1 texel the blocks stop halving, so size the image from the sums.
    int W = 0, H = 0, sx = 0, sy = 0;
    for (const Image& lv : p.levels) {
        W = std::max(W, sx + 2 * lv.width());
        H = std::max(H, sy + 2 * lv.height());
        sx += lv.width();
        sy += lv.height();
    }
    Image out(W, H, 1, l0.storage());
    out.spec().channel_names = {"Y"};
    out.spec().colorspace = l0.spec().colorspace;
    out.spec().original_type = l0.spec().original_type;
    int ox = 0, oy = 0;  // where this level's 2w×2h block starts
    for (const Image& lv : p.levels) {
        const int w = lv.width(), h = lv.height();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                out.set(ox + x, oy + y, 0, lv.get(x, y, 0));          // R top-left
                out.set(ox + w + x, oy + y, 0, lv.get(x, y, 1));      // G top-right
                out.set(ox + x, oy + h + y, 0, lv.get(x, y, 2));      // B bottom-left
            }
        ox += w;
        oy += h;
    }
    return out;
}

Pyramid williams_unpack(const Image& img, int w0, int h0, int levels, Rounding r) {
    Pyramid p;
    p.rounding = r;
    int ox = 0, oy = 0;
    for (int k = 0; k < levels; ++k) {
        const int w = level_size(w0, k, r), h = level_size(h0, k, r);
        if (ox + 2 * w > img.width() || oy + 2 * h > img.height())
            throw Error("Williams image is too small for its recorded levels");
        Image lv(w, h, 3, img.storage());
        lv.spec().colorspace = img.spec().colorspace;
        lv.spec().original_type = img.spec().original_type;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                lv.set(x, y, 0, img.get(ox + x, oy + y, 0));
                lv.set(x, y, 1, img.get(ox + w + x, oy + y, 0));
                lv.set(x, y, 2, img.get(ox + x, oy + h + y, 0));
            }
        p.levels.push_back(std::move(lv));
        ox += w;
        oy += h;
    }
    return p;
}

void write_pyramid(const std::string& path, const Pyramid& p, const TextureWriteOptions& o) {
    if (p.levels.empty()) throw Error(path, "no levels to write");
    switch (o.layout) {
        case Layout::levels: {
            if (path.find("%d") == std::string::npos) throw UsageError("per-level output needs '%d' in the file name");
            std::vector<std::unique_ptr<AtomicOutput>> outs;  // commit all only when all are written
            for (std::size_t k = 0; k < p.levels.size(); ++k) {
                const std::string dest = level_path(path, p.first_level + int(k));
                outs.push_back(std::make_unique<AtomicOutput>(dest));
                WriteOptions wo;
                wo.type = o.type;
                wo.compression = o.compression;
                write_image_into(outs.back()->path(), dest, p.levels[k], wo);
            }
            for (auto& out : outs) out->commit();
            return;
        }
        case Layout::williams: {
            Image img = williams_pack(p);
            img.spec().metadata["parvo:layout"] = "williams";
            img.spec().metadata["parvo:levels"] = std::to_string(p.levels.size());
            img.spec().metadata["parvo:width"] = std::to_string(p.levels[0].width());
            img.spec().metadata["parvo:height"] = std::to_string(p.levels[0].height());
            img.spec().metadata["parvo:rounding"] = std::string(to_string(p.rounding));
            img.spec().metadata["parvo:filter"] = std::string(to_string(p.filter));
            WriteOptions wo;
            wo.type = o.type;
            wo.compression = o.compression;
            wo.format = o.format;
            write_image(path, img, wo);
            return;
        }
        case Layout::mip: {
            const std::string ext = o.format.empty() ? "exr" : o.format;
            AtomicOutput out(path, ext);
            TextureWriteOptions piped = o;
            piped.compression = output_compression(path, ext, o.compression);
            write_mip_file(out.path(), path == "-" ? "<stdout>" : path, p, piped);
            out.commit();
            return;
        }
        case Layout::rip: throw UsageError("a RIP map is written with write_rip");
    }
}

void write_rip(const std::string& path, const RipMap& r, const TextureWriteOptions& o) {
    std::vector<const Image*> levels;
    for (const Image& lv : r.levels) levels.push_back(&lv);
    Attributes attrs = r.at(0, 0).spec().metadata;
    attrs["wrapmodes"] = to_string(r.wrap);
    attrs["textureformat"] = "Plain Texture";
    attrs["parvo:rounding"] = std::string(to_string(r.rounding));
    AtomicOutput out(path, "exr");
    TextureWriteOptions piped = o;
    piped.compression = output_compression(path, "exr", o.compression);
    write_tiled_exr(out.path(), path == "-" ? "<stdout>" : path, levels, r.nx, r.ny, true, r.rounding, attrs, tiled(piped));
    out.commit();
}

RipMap read_rip(const std::string& path, const ReadOptions& ro) {
    RipLevels file = read_rip_levels(path, ro);
    RipMap r;
    r.nx = file.nx;
    r.ny = file.ny;
    r.rounding = file.rounding;
    r.levels = std::move(file.levels);
    if (auto w = file.attrs.find("wrapmodes"); w != file.attrs.end()) r.wrap = parse_wrap(w->second);
    return r;
}

Pyramid read_pyramid(const std::string& path, const ReadOptions& ro) {
    const ImageInfo info = probe_image(path, ro);
    Pyramid p;
    const auto& md = info.spec.metadata;
    auto get = [&](const char* k) { auto it = md.find(k); return it == md.end() ? std::string() : it->second; };
    if (get("parvo:rounding") == "up") p.rounding = Rounding::up;
    if (!get("parvo:filter").empty()) p.filter = parse_enum<Filter>(get("parvo:filter"));
    if (!get("wrapmodes").empty()) p.wrap = parse_wrap(get("wrapmodes"));
    if (get("parvo:layout") == "williams") {
        const Image img = read_image(path, ro);
        Pyramid w = williams_unpack(img, std::stoi(get("parvo:width")), std::stoi(get("parvo:height")),
                                    std::stoi(get("parvo:levels")), p.rounding);
        w.filter = p.filter;
        return w;
    }
    if (path == "-" && info.levels.size() > 1) throw Error("<stdin>", "MIP files can't be read from standard input");
    for (std::size_t k = 0; k < info.levels.size(); ++k) {
        ReadOptions r = ro;
        r.miplevel = int(k);
        p.levels.push_back(read_image(path, r));
    }
    read_place(path, md, p);
    return p;
}

}  // namespace parvo

namespace parvo::detail {

// For the streamed writer (texfile_stream.cpp): what write_mip_file gives parvo's TIFF writer.
Attributes tiff_mip_attributes(const Pyramid& p) { return tiff_attributes(mip_attributes(p), p); }
Attributes exr_mip_attributes(const Pyramid& p) { return exr_attributes(mip_attributes(p), p); }
TiledOptions tiled_options(const TextureWriteOptions& o) { return tiled(o); }

}  // namespace parvo::detail
