// The one table of maketx options (man/man1/parvo-maketx.1 shows it). A row whose `apply` is
// empty is refused with its `what`; merging another branch's feature means filling its row.
#include "maketx_table.h"

#include <parvo/error.h>

#include <fmt/format.h>

#include <functional>

namespace parvo::maketx {

namespace {

using Args = std::vector<std::string>;
struct Row {
    const char* name;  // CLI11 spelling
    int nargs;
    const char* what;  // mapped: what parvo does; refused: why
    std::function<void(cli::MkmipFront&, Said&, const Args&)> apply;  // empty: refused
};

bool numeric(const std::string& s) {
    std::size_t pos = 0;
    try {
        std::stod(s, &pos);
    } catch (...) {
        return false;
    }
    return pos == s.size();
}

const std::vector<Row>& rows() {
    using F = cli::MkmipFront;
    static const std::vector<Row> r = {
        {"-o", 1, "output file", [](F& f, Said&, const Args& a) { f.files.output = a[0]; }},
        {"--format", 1, "accepted when it names the output's own format (openexr, tiff)",
         [](F&, Said& s, const Args& a) { s.format = a[0]; }},
        {"--nchannels", 1, "--channels N", [](F& f, Said&, const Args& a) { f.o.shape.channels = std::stoi(a[0]); }},
        {"--chnames", 1, "--channel-names LIST", [](F& f, Said&, const Args& a) { f.channel_names = a[0]; }},
        {"-d", 1, "-d TYPE (uint8, uint16, half, float; parvo has no signed integers)",
         [](F&, Said& s, const Args& a) { s.type = a[0]; }},
        {"--tile", 2, "--tile WxH", [](F&, Said& s, const Args& a) {
             s.tile_w = std::stoi(a[0]), s.tile_h = std::stoi(a[1]);
         }},
        {"--separate", 0, "parvo writes separate planes only as PRMan's files (--prman)", {}},
        {"--compression", 1, "--compression NAME", [](F& f, Said&, const Args& a) { f.o.write.compression = a[0]; }},
        {"--fovcot", 1, "parvo writes no fovcot attribute", {}},
        {"--wrap", 1, "--wrap MODE", [](F&, Said& s, const Args& a) { s.wrap = a[0]; }},
        {"--swrap", 1, "--wrap S,T (the s part)", [](F&, Said& s, const Args& a) { s.swrap = a[0]; }},
        {"--twrap", 1, "--wrap S,T (the t part)", [](F&, Said& s, const Args& a) { s.twrap = a[0]; }},
        {"--resize", 0, "parvo builds the pyramid of any size without resizing to a power of two", {}},
        {"--noresize", 0, "the default", [](F&, Said&, const Args&) {}},
        {"--filter", 1, "-f NAME for box, triangle, gaussian, lanczos3, mitchell, bspline; other maketx filters are refused",
         [](F&, Said& s, const Args& a) { s.filter = a[0]; }},
        {"--hicomp", 0, "--highlight-compression with filters other than box (maketx's box ignores it)",
         [](F&, Said& s, const Args&) { s.hicomp = true; }},
        {"--sharpen", 1, "--sharpen A: parvo's mask of each level at its own scale (maketx's sharpens each step's input)",
         [](F&, Said& s, const Args& a) { s.sharpen = a[0]; }},
        {"--nomipmap", 0, "--coarsest 0 (TIFF only: parvo's OpenEXR files hold the whole chain)",
         [](F&, Said& s, const Args&) { s.nomipmap = true; }},
        {"--checknan", 0, "the default: mkmip refuses non-finite pixels unless --fixnan repairs them first",
         [](F&, Said&, const Args&) {}},
        {"--fixnan", 1, "--fixnan none|black|box3", [](F& f, Said&, const Args& a) {
             f.o.pyramid.fix_nan = parse_enum<FixNan>(a[0]);
         }},
        {"--fullpixels", 0, "parvo keeps the input's windows", {}},
        {"--Mcamera", 16, "parvo writes no camera matrices", {}},
        {"--Mscreen", 16, "parvo writes no camera matrices", {}},
        {"--MNDC", 16, "parvo writes no camera matrices", {}},
        {"--prman-metadata", 0, "--prman-metadata (PixarTextureFormat; no Exif directory in TIFF)",
         [](F& f, Said&, const Args&) { f.o.prman_metadata = true; }},
        {"--attrib", 2, "--attrib NAME=VALUE for a text VALUE (maketx types a numeric one: use --sattrib for text)",
         [](F& f, Said&, const Args& a) {
             if (numeric(a[1]))
                 throw UsageError("maketx option --attrib " + a[0] + " " + a[1] +
                                  ": a numeric value would be an int or float attribute, parvo writes text ones (--sattrib)");
             f.attributes.push_back(a[0] + "=" + a[1]);
         }},
        {"--sattrib", 2, "--attrib NAME=VALUE", [](F& f, Said&, const Args& a) { f.attributes.push_back(a[0] + "=" + a[1]); }},
        {"--sansattrib", 0, "nothing: parvo writes no command line into the file", [](F&, Said&, const Args&) {}},
        {"--constant-color-detect", 0, "--detect constant", [](F& f, Said&, const Args&) { f.o.shape.constant = true; }},
        {"--monochrome-detect", 0, "--detect monochrome", [](F& f, Said&, const Args&) { f.o.shape.monochrome = true; }},
        {"--opaque-detect", 0, "--detect opaque", [](F& f, Said&, const Args&) { f.o.shape.opaque = true; }},
        {"--no-compute-average", 0, "parvo always writes oiio:AverageColor", {}},
        {"--ignore-unassoc", 0, "parvo reads alpha as the file says", {}},
        {"--runstats", 0, "the time summary on stderr (as -v)", [](F& f, Said&, const Args&) { f.runstats = true; }},
        {"--mipimage", 1, "parvo builds every level itself", {}},
        {"--cdf", 0, "Gaussian CDF tables are not written by parvo", {}},
        {"--cdfsigma", 1, "Gaussian CDF tables are not written by parvo", {}},
        {"--cdfbits", 1, "Gaussian CDF tables are not written by parvo", {}},
        {"--shadow", 0, "shadow maps are not made by parvo", {}},
        {"--envlatl", 0, "--latlong (the file's wrap is periodic,clamp whatever --wrap says, as in maketx)",
         [](F& f, Said&, const Args&) { f.o.latlong = true; }},
        {"--lightprobe", 0, "light probes are not converted by parvo", {}},
        {"--bumpslopes", 0, "--bumpslopes (height maps)", [](F& f, Said&, const Args&) { f.o.bumpslopes = true; }},
        {"--uvslopes_scale", 1, "parvo's bump slopes are in texel space", {}},
        {"--bumpformat", 1, "parvo's --bumpslopes takes height maps only", {}},
        {"--handed", 1, "parvo writes no handedness", {}},
        // Colour management and update mode land with the ocio and batch branches.
        {"--colorconfig", 1, "--ocio-config FILE", [](F& f, Said&, const Args& a) { f.color.config = a[0]; }},
        {"--colorconvert", 2, "--colorconvert FROM TO (filtered in the config's scene_linear: the same as maketx when TO is it)",
         [](F& f, Said&, const Args& a) { f.color.convert = a; }},
        {"-u", 0, "mkmip's -u: skip an input whose output is newer and records the same build key",
         [](F& f, Said&, const Args&) { f.files.update = true; }},
        {"--unpremult", 0, "nothing: as in maketx it acts only with --colorconvert", [](F&, Said&, const Args&) {}},
        {"--prman", 0, "--prman (over --tile, as maketx; 16-bit TIFF refused)", [](F&, Said& s, const Args&) { s.prman = true; }},
        {"--oiio", 0, "--tile 64 (contiguous channels, parvo's default)", [](F&, Said& s, const Args&) { s.oiio = true; }},
        {"--hash", 0, "nothing: the fingerprint is always written, as by maketx", [](F&, Said&, const Args&) {}},
    };
    return r;
}

}  // namespace

void add_maketx_options(CLI::App& app, cli::MkmipFront& f, Said& said) {
    for (const Row& row : rows()) {
        const std::string name = row.name;
        const std::string help = row.apply ? std::string(row.what) : std::string("Refused: ") + row.what;
        auto act = [&f, &said, &row, name](const Args& a) {
            if (row.apply) row.apply(f, said, a);
            else said.refused.push_back(name + " is not supported: " + row.what);
        };
        if (row.nargs == 0)
            app.add_flag_function(name, [act](std::int64_t) { act({}); }, help);
        else
            app.add_option_function<Args>(name, act, help)->expected(row.nargs)->allow_extra_args(false)->trigger_on_parse();
    }
}

}  // namespace parvo::maketx

namespace parvo::maketx {

namespace {

// maketx's filter names that mean parvo's filter of the same name.
Filter filter_for(const std::string& name) {
    for (const auto& [v, n] : EnumNames<Filter>::names)
        if (n == name && v != Filter::kaiser) return v;
    throw UsageError("maketx option --filter " + name +
                     " is not supported: parvo-maketx maps box, triangle, gaussian, lanczos3, mitchell and bspline");
}

std::string format_of(const std::string& output) {
    const std::string ext = file_extension(output);
    return ext == "exr" ? "openexr" : ext == "tx" || ext == "tif" || ext == "tiff" ? "tiff" : ext;
}

}  // namespace

void resolve(const Said& s, cli::MkmipFront& f) {
    if (!s.refused.empty()) {
        std::string all;
        for (const std::string& r : s.refused) all += (all.empty() ? "" : "; ") + r;
        throw UsageError("maketx option " + all);
    }
    f.o.pyramid.filter = filter_for(s.filter);
    if (!s.sharpen.empty()) {  // checked as mkmip's --sharpen
        char* end = nullptr;
        const float a = std::strtof(s.sharpen.c_str(), &end);
        if (end == s.sharpen.c_str() || *end || !(a >= 0 && a <= 100))
            throw UsageError("maketx option --sharpen " + s.sharpen + ": parvo sharpens by an amount in [0, 100]");
        f.o.pyramid.sharpen = a;
    }
    // maketx's words, so equal pixels give maketx's fingerprint (run_mkmip adds parvo's sharpening).
    f.o.fingerprint_extra = s.filter + " " + (s.hicomp ? "highlightcomp=1 " : "");
    f.o.pyramid.highlight_compress = s.hicomp && s.filter != "box";
    f.o.software = std::string("maketx-compatible parvo-maketx ") + version_string();
    // maketx's --wrap is what the file records; its filters clamp at the edges, so a black axis
    // is filtered clamped (blending black into the levels would darken the edges twice).
    const Wrap file = parse_wrap((s.swrap.empty() ? s.wrap : s.swrap) + "," + (s.twrap.empty() ? s.wrap : s.twrap));
    auto filtered = [](WrapMode m) { return m == WrapMode::black ? WrapMode::clamp : m; };
    if (!f.o.latlong) f.o.file_wrap = file;
    if (!f.o.latlong) f.wrap = fmt::format("{},{}", to_string(filtered(file.s)), to_string(filtered(file.t)));
    if (s.type == "sint8" || s.type == "sint16" || s.type == "double")
        throw UsageError("maketx option -d " + s.type + " is not supported: parvo writes uint8, uint16, half and float");
    f.type = s.type;
    if (s.prman && s.oiio)
        throw UsageError("maketx options --prman and --oiio are mutually exclusive (as in maketx)");
    if (s.prman) {
        f.o.prman = true;  // its tiles win over --tile, as maketx applies the preset after it
    } else if (s.oiio) {
        f.o.write.tile = 64;  // maketx applies the preset after --tile
    } else if (s.tile_w || s.tile_h) {
        f.tile = std::to_string(s.tile_w) + "x" + std::to_string(s.tile_h);  // checked as mkmip's --tile WxH
    }
    if (!s.format.empty() && s.format != format_of(f.files.output))
        throw UsageError("maketx option --format " + s.format + " is not supported: parvo writes the format the output name says (" +
                         format_of(f.files.output) + ")");
    if (s.nomipmap) {
        if (file_extension(f.files.output) == "exr")
            throw UsageError("maketx option --nomipmap is not supported for OpenEXR: parvo's OpenEXR textures hold the whole chain");
        f.o.pyramid.coarsest = 0;
    }
    if (f.color.convert.empty()) f.color.space = "raw";  // maketx filters the values as stored (no sRGB decoding)
}

}  // namespace parvo::maketx
