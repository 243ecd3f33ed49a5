// Finds and loads libparvo_oiio.so (see oiio_plugin.h) once, on first use.
#include "oiio_plugin.h"

#include <parvo/error.h>

#include <dlfcn.h>
#include <fmt/format.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <mutex>
#include <vector>

namespace parvo::detail {

#if PARVO_OIIO
namespace {

constexpr const char* plugin_name = "libparvo_oiio.so";

// Where to look, in order: $PARVO_OIIO_PLUGIN alone when set; beside the program as installed
// (bin/../lib/parvo); for a program in parvo's own build tree (its tools and tests), that tree;
// the install prefix (programs of other projects linking parvo). An installed program never
// looks into the build tree it was compiled in.
std::vector<std::string> candidates() {
    if (const char* env = std::getenv("PARVO_OIIO_PLUGIN"); env && *env) return {env};
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    const std::string exe = n > 0 ? std::string(buf, std::size_t(n)) : "";
    std::vector<std::string> out;
    if (!exe.empty()) out.push_back(exe.substr(0, exe.find_last_of('/')) + "/" PARVO_PLUGIN_FROM_BINDIR "/" + plugin_name);
    if (!exe.empty() && exe.rfind(PARVO_BUILD_ROOT "/", 0) == 0)
        out.push_back(PARVO_PLUGIN_BUILD_DIR "/" + std::string(plugin_name));
    out.push_back(PARVO_PLUGIN_INSTALL_DIR "/" + std::string(plugin_name));
    return out;
}

const OiioPlugin* load() {
    std::string tried;
    for (const std::string& path : candidates()) {
        char real[PATH_MAX];
        if (::access(path.c_str(), R_OK) != 0 || !::realpath(path.c_str(), real)) {
            tried += (tried.empty() ? "" : ", ") + path;
            continue;
        }
        void* h = ::dlopen(real, RTLD_NOW | RTLD_LOCAL);
        if (!h) throw Error(path, fmt::format("cannot load the OpenImageIO plugin: {}", ::dlerror()));
        auto entry = reinterpret_cast<const OiioPlugin* (*)()>(::dlsym(h, "parvo_oiio_plugin"));
        const OiioPlugin* p = entry ? entry() : nullptr;
        if (!p || p->abi != oiio_plugin_abi)
            throw Error(path, "is not the OpenImageIO plugin of this parvo build (reinstall parvo)");
        return p;  // never unloaded: OIIO keeps threads and static state
    }
    throw Error(fmt::format("{} not found (looked at {}); image formats other than OpenEXR need it", plugin_name,
                            tried));
}

}  // namespace

const OiioPlugin& oiio(const std::string&, const std::string&) {
    static std::mutex m;
    static const OiioPlugin* plugin = nullptr;
    std::lock_guard<std::mutex> lock(m);
    if (!plugin) plugin = load();  // a failure is retried on the next call
    return *plugin;
}
#else
const OiioPlugin& oiio(const std::string& file, const std::string& need) {
    throw Error(file, fmt::format("{} needs OpenImageIO, which this build of parvo has not (built with "
                                  "PARVO_OIIO=OFF: its own codecs take the common kinds of OpenEXR, PNG and TIFF)",
                                  need));
}
#endif

}  // namespace parvo::detail
