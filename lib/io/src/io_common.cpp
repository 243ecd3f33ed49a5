// The parts of io both sides of the OIIO plugin use (see oiio_plugin.h): memory caps, file
// extensions, one-line messages. Nothing here loads the plugin.
#include <parvo/io.h>

#include "io_internal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <unistd.h>

namespace parvo {

std::size_t default_memory_cap() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    double ram = pages > 0 && size > 0 ? double(pages) * double(size) : double(std::size_t(8) << 30);
    // In a container the cgroup limit, not the machine, is what an allocation runs into.
    std::ifstream cg("/sys/fs/cgroup/memory.max");
    double limit = 0;
    if (cg >> limit && limit > 0) ram = std::min(ram, limit);
    return std::size_t(ram / 2);
}

void require_memory(const std::string& file, double bytes, std::size_t cap, const std::string& what) {
    if (bytes > double(cap))
        throw Error(file, fmt::format("{} needs {:.0f} MiB, over the memory cap of {} MiB", what,
                                      std::ceil(bytes / 1048576.0), cap >> 20),
                    Remedy::memory_cap);
}

std::size_t parse_memory_size(const std::string& text) {
    const std::string bad = "memory size '" + printable(text) + "' ";
    // Digits, an optional fraction, an optional unit: no signs, exponents, hex or spaces.
    std::size_t i = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    const std::size_t int_end = i;
    if (i < text.size() && text[i] == '.') {
        ++i;
        while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
    }
    if (int_end == 0 || i > 24) throw UsageError(bad + "is not a number with an optional unit (e.g. 512M, 4G)");
    const double v = std::strtod(text.substr(0, i).c_str(), nullptr);
    const std::string unit = text.substr(i);
    double mul = 0;
    if (unit.empty() || unit == "B") mul = 1;
    else if (unit == "K" || unit == "k" || unit == "KiB") mul = 1024.0;
    else if (unit == "M" || unit == "m" || unit == "MiB") mul = 1048576.0;
    else if (unit == "G" || unit == "g" || unit == "GiB") mul = 1073741824.0;
    else if (unit == "T" || unit == "t" || unit == "TiB") mul = 1099511627776.0;
    else throw UsageError(bad + "has an unknown unit '" + printable(unit) + "' (K, M, G, T)");
    const double bytes = v * mul;
    if (!(bytes >= 1)) throw UsageError(bad + "must be at least 1 byte");
    if (bytes > 1e18) throw UsageError(bad + "is too large");
    return std::size_t(bytes);
}

ColorSpace detail::colorspace_from_name(std::string cs, DataType original, const std::string& format) {
    std::transform(cs.begin(), cs.end(), cs.begin(), ::tolower);
    if (cs == "srgb" || cs == "srgb_texture" || cs == "srgb_rec709_scene") return ColorSpace::srgb;
    if (cs == "linear" || cs == "lin_srgb" || cs == "lin_rec709" || cs == "scene_linear") return ColorSpace::linear;
    if (original == DataType::uint8 &&
        (format == "png" || format == "jpeg" || format == "bmp" || format == "targa" || format == "gif"))
        return ColorSpace::srgb;
    return ColorSpace::linear;
}

std::string file_extension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    std::transform(e.begin(), e.end(), e.begin(), ::tolower);
    return e;
}

namespace detail {

// The file is named once, in front; drop the copies OIIO's messages repeat.
std::string one_line(std::string msg, const std::string& real, const std::string& shown) {
    auto replace_all = [&msg](const std::string& from, const std::string& to) {
        for (std::size_t p = 0; !from.empty() && (p = msg.find(from, p)) != std::string::npos; p += to.size())
            msg.replace(p, from.size(), to);
    };
    replace_all(" (\"" + real + "\")", "");
    replace_all(" for \"" + real + "\"", "");
    replace_all(" from image file \"" + real + "\"", "");
    replace_all("\"" + real + "\"", "the file");
    replace_all(real, shown);
    std::string out;
    for (char c : msg) {
        if (c == '\n' || c == '\r') {
            if (!out.empty() && out.back() != ' ') out += "; ";
        } else {
            out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
        }
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
    if (out.size() > 400) out = out.substr(0, 400) + "...";
    return out;
}

}  // namespace detail

}  // namespace parvo
