// The chunks of a PNG before its pixels, as libpng writes what OIIO's PNGOutput gives it, and
// OIIO's thread count (which values its conversion rounds which way): io_png_write.h.
#include "io_png_write.h"

#include <libdeflate.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdlib>
#include <optional>
#include <set>
#include <string_view>
#include <strings.h>
#include <thread>

namespace parvo::detail {

namespace {

using u8 = unsigned char;

void put32(std::string& s, uint32_t v) {
    for (int i = 24; i >= 0; i -= 8) s += char(v >> i);
}

void add_chunk(std::string& out, const char* type, const std::string& data) {
    put32(out, uint32_t(data.size()));
    const std::size_t at = out.size();
    out += type;
    out += data;
    put32(out, libdeflate_crc32(0, out.data() + at, out.size() - at));
}

bool ieq(const std::string& a, const char* b) { return strcasecmp(a.c_str(), b) == 0; }

// libpng's keyword rules (png_check_keyword): 1-79 printable Latin-1 bytes, single inner spaces.
bool plain_keyword(const std::string& k) {
    if (k.empty() || k.size() > 79 || k.front() == ' ' || k.back() == ' ') return false;
    for (std::size_t i = 0; i < k.size(); ++i) {
        const auto c = u8(k[i]);
        if (c == ' ' ? k[i - 1] == ' ' : !((c > 32 && c <= 126) || c >= 161)) return false;
    }
    return true;
}

// OIIO 2.4's Strutil::parse_int: blanks, a sign, decimal digits saturating at int's range.
bool parse_int(std::string_view& s, int& v) {
    std::size_t i = 0;
    while (i < s.size() && std::isspace(u8(s[i]))) ++i;
    const bool neg = i < s.size() && s[i] == '-';
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    const int64_t limit = neg ? -int64_t(INT_MIN) : INT_MAX;
    int64_t acc = 0;
    const std::size_t first = i;
    for (; i < s.size() && std::isdigit(u8(s[i])); ++i) acc = std::min(acc * 10 + (s[i] - '0'), limit + 1);
    if (i == first) return false;
    v = acc > limit ? (neg ? INT_MIN : INT_MAX) : int(neg ? -acc : acc);
    s.remove_prefix(i);
    return true;
}

// A tIME chunk's data from a DateTime as OIIO's Strutil::scan_datetime reads it; none if it
// does not parse (OIIO then drops the attribute).
std::optional<std::string> png_time(const std::string& text) {
    std::string_view s = text;
    int t[6];
    auto sep = [&](bool date) {
        if (s.empty() || !(s[0] == ':' || (date && (s[0] == '-' || s[0] == '/')))) return false;
        s.remove_prefix(1);
        return true;
    };
    if (!(parse_int(s, t[0]) && sep(true) && parse_int(s, t[1]) && sep(true) && parse_int(s, t[2]) &&
          parse_int(s, t[3]) && sep(false) && parse_int(s, t[4]) && sep(false) && parse_int(s, t[5])))
        return std::nullopt;
    if (t[1] < 1 || t[1] > 12 || t[2] < 1 || t[2] > 31 || t[3] < 0 || t[3] > 23 || t[4] < 0 || t[4] > 59 || t[5] < 0 ||
        t[5] > 59)
        return std::nullopt;
    std::string d{char(t[0] >> 8), char(t[0])};
    for (int i = 1; i < 6; ++i) d += char(t[i]);
    return d;
}

// pHYs for a ResolutionUnit alone (OIIO's write_info: 100 pixels per unit, in metres).
std::string png_phys(const std::string& unit) {
    int type = 0;
    float scale = 1;
    if (ieq(unit, "meter") || ieq(unit, "m")) type = 1;
    else if (ieq(unit, "cm")) type = 1, scale = 100;
    else if (ieq(unit, "inch") || ieq(unit, "in")) type = 1, scale = float(100.0 / 2.54);
    const auto n = uint32_t(100.0f * scale);
    std::string d;
    put32(d, n);
    put32(d, n);
    return d + char(type);
}

// The metadata's pHYs, tIME and tEXt chunks, in libpng's order; none where OIIO must decide.
std::optional<std::string> metadata_chunks(const ImageSpec& s) {
    std::string phys, time, text;
    std::set<std::string> seen;
    for (const auto& [k, v] : s.metadata) {
        if (k == "compression" || k.rfind("oiio:", 0) == 0) continue;  // write_oiio leaves these out
        std::string lower(k);
        for (char& c : lower) c = char(std::tolower(u8(c)));
        if (k.empty() || !seen.insert(lower).second) return std::nullopt;  // OIIO merges keys equal but for case
        if (lower.rfind("oiio:", 0) == 0 || lower.rfind("png:", 0) == 0 || lower == "xresolution" ||
            lower == "yresolution" || lower == "pixelaspectratio" || lower == "iccprofile")
            return std::nullopt;
        if (lower == "compression" || lower == "planarconfig") continue;
        if (lower == "resolutionunit") {
            if (!v.empty()) add_chunk(phys, "pHYs", png_phys(v));
            continue;
        }
        if (lower == "datetime") {
            if (auto t = png_time(v)) add_chunk(time, "tIME", *t);
            continue;
        }
        const std::string key = lower == "artist" ? "Author"
                                : lower == "name" || lower == "documentname" ? "Title"
                                : lower == "description" || lower == "imagedescription" ? "Description"
                                                                                       : k;
        if (!plain_keyword(key)) return std::nullopt;
        add_chunk(text, "tEXt", key + '\0' + std::string(v.c_str()));  // libpng stops at a NUL
    }
    const auto named = s.metadata.find("parvo:colorspace");  // an OpenColorIO config's name (parvo/ocio.h)
    const std::string cs = named != s.metadata.end() ? named->second : s.colorspace == ColorSpace::srgb ? "sRGB" : "Linear";
    add_chunk(text, "tEXt", std::string("oiio:ColorSpace") + '\0' + cs);
    return phys + time + text;
}

}  // namespace

std::optional<std::string> png_head(const ImageSpec& s, DataType type, int channels) {
    std::optional<std::string> meta = metadata_chunks(s);
    if (!meta) return std::nullopt;
    std::string out("\x89PNG\r\n\x1a\n", 8), d;
    put32(d, uint32_t(s.width));
    put32(d, uint32_t(s.height));
    static const char colour[] = {0, 4, 2, 6};  // Y, YA, RGB, RGBA
    d += {char(type == DataType::uint16 ? 16 : 8), colour[channels - 1], 0, 0, 0};
    add_chunk(out, "IHDR", d);
    d.clear();
    if (s.colorspace == ColorSpace::srgb) {  // png_set_sRGB_gAMA_and_cHRM, absolute intent
        put32(d, 45455);
        add_chunk(out, "gAMA", d);
        add_chunk(out, "sRGB", std::string(1, '\3'));
        d.clear();
        for (uint32_t v : {31270u, 32900u, 64000u, 33000u, 30000u, 60000u, 15000u, 6000u}) put32(d, v);
        add_chunk(out, "cHRM", d);
    } else {  // OIIO's "Linear": gamma 1
        put32(d, 100000);
        add_chunk(out, "gAMA", d);
    }
    d.clear();
    put32(d, uint32_t(s.data_window.x));
    put32(d, uint32_t(s.data_window.y));
    add_chunk(out, "oFFs", d + '\0');  // OIIO always writes it, in pixels
    return out + *meta;
}


// OIIO's parallel_convert_from_float splits a row into tasks of max(1, n / (2 × threads))
// values; its threads: $OPENIMAGEIO_THREADS, else $CUE_THREADS, else the hardware's, at least 2.
int oiio_threads() {
    const char* e = std::getenv("OPENIMAGEIO_THREADS");
    if (!e) e = std::getenv("CUE_THREADS");
    std::string_view s = e ? e : "";
    int n = 0;
    if (!parse_int(s, n) || n < 1) n = int(std::thread::hardware_concurrency());
    return std::max(2, n);
}

}  // namespace parvo::detail
