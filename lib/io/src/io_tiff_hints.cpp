// Parts of the spec OIIO's TIFF reader gives (readspec), for io_tiff_read.cpp: the windows and
// the hints in ImageDescription.
#include "io_internal.h"

#include <strings.h>
#include <tiffio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include <string>
#include <string_view>

namespace parvo::detail {

namespace {

// "OpenImageIO X.Y.Z ..." before 1.8.3 wrote positions in pixels; OIIO then ignores the
// resolution. False when the field may say so (declined: not worth reproducing).
bool position_units_known(TIFF* t) {
    const char* sw = nullptr;
    if (!TIFFGetField(t, TIFFTAG_SOFTWARE, &sw) || !sw) return true;
    std::string_view s(sw);
    while (!s.empty() && (s[0] == ' ' || s[0] == '\t' || s[0] == '\n' || s[0] == '\r')) s.remove_prefix(1);
    if (s.rfind("OpenImageIO", 0) != 0) return true;
    int major = 0, minor = 0, patch = 0;
    return std::sscanf(s.data() + 11, "%d.%d.%d", &major, &minor, &patch) == 3 && major >= 0 &&
           minor >= 0 && patch >= 0 && major * 10000 + minor * 100 + patch >= 10803;
}

// Data and display windows as OIIO's readspec sets them: XPOSITION/YPOSITION times the resolution,
// the Pixar full size at origin 0 (TIFF has no tag for a full-window origin).
}  // namespace

bool tiff_windows(TIFF* t, ImageSpec& s) {
    float xpos = 0, ypos = 0;
    TIFFGetField(t, TIFFTAG_XPOSITION, &xpos);
    TIFFGetField(t, TIFFTAG_YPOSITION, &ypos);
    s.data_window = Window{0, 0, s.width, s.height};
    if (xpos != 0 || ypos != 0) {
        float xres = 1, yres = 1;
        TIFFGetField(t, TIFFTAG_XRESOLUTION, &xres);
        TIFFGetField(t, TIFFTAG_YRESOLUTION, &yres);
        const float x = xpos * xres, y = ypos * yres;
        if (!position_units_known(t) || !(std::fabs(x) < 2e9f) || !(std::fabs(y) < 2e9f)) return false;
        s.data_window.x = int(x), s.data_window.y = int(y);
    }
    s.display_window = s.data_window;
    uint32_t fw = 0, fh = 0;
    if (TIFFGetField(t, TIFFTAG_PIXAR_IMAGEFULLWIDTH, &fw) == 1 && TIFFGetField(t, TIFFTAG_PIXAR_IMAGEFULLLENGTH, &fh) == 1 &&
        fw > 0 && fh > 0) {
        if (fw > INT32_MAX || fh > INT32_MAX) return false;
        s.display_window = Window{0, 0, int(fw), int(fh)};
    }
    return true;
}


namespace {

bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// OIIO's Strutil::excise_string_after_head: the word after `head`, cut out of `str` with the
// blanks after it.
std::string excise(std::string& str, std::string_view head) {
    const std::size_t at = str.find(head);
    if (at == std::string::npos) return "";
    std::string_view s(str);
    s.remove_prefix(at + head.size());
    std::size_t n = 0;
    while (n < s.size() && !space(s[n])) ++n;
    std::string word(s.substr(0, n));
    s.remove_prefix(n);
    while (!s.empty() && space(s.front())) s.remove_prefix(1);
    str = str.substr(0, at) + std::string(s);
    return word;
}

// The hints maketx and OIIO hide in ImageDescription become attributes of their own, and
// oiio:SHA-1 is dropped from files that are not maketx textures (readspec and
// check_texture_metadata_sanity; the ConstantColor/AverageColor erase there misspells the names).
}  // namespace

void description_hints(std::map<std::string, std::string>& md, bool tiled) {
    const auto get = [&](const char* k) { auto it = md.find(k); return it == md.end() ? std::string() : it->second; };
    std::string desc = get("ImageDescription");
    bool updated = false;
    const auto take = [&](const std::string& v, const char* key) {
        if (v.empty()) return;
        md[key] = v;
        updated = true;
    };
    take(excise(desc, "oiio:ConstantColor="), "oiio:ConstantColor");
    take(excise(desc, "oiio:AverageColor="), "oiio:AverageColor");
    std::string sha = excise(desc, "oiio:SHA-1=");
    if (sha.empty()) sha = excise(desc, "SHA-1=");
    take(sha, "oiio:SHA-1");
    const std::string handed = excise(desc, "oiio:handed=");
    if (handed == "left" || handed == "right") take(handed, "handed");
    if (updated) {
        const auto first = desc.find_first_not_of(" \t\n\r");
        if (first != std::string::npos) md["ImageDescription"] = desc;
        else md.erase("ImageDescription");
    }
    const std::string sw = get("Software");
    if (get("textureformat").empty() || !tiled ||
        (strncasecmp(sw.c_str(), "OpenImageIO", 11) != 0 && strncasecmp(sw.c_str(), "maketx", 6) != 0))
        md.erase("oiio:SHA-1");
}

}  // namespace parvo::detail
