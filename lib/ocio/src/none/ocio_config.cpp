// ColorConfig in a build without OpenColorIO (CMake PARVO_OCIO=OFF): the built-in colour
// spaces (linear, srgb, raw) still work; anything needing a config is one usage error.
#include <parvo/error.h>
#include <parvo/ocio.h>

namespace parvo {

struct ColorConfig::Impl {};

namespace {
[[noreturn]] void absent() {
    throw UsageError(
        "parvo was built without OpenColorIO: only the built-in colour spaces auto, linear, srgb and raw work (no "
        "configs, displays or views)");
}
}  // namespace

bool ColorConfig::available() { return false; }
std::shared_ptr<const ColorConfig> ColorConfig::open(const std::string&) { absent(); }
std::vector<std::string> ColorConfig::spaces() const { absent(); }
std::string ColorConfig::resolve(const std::string&) const { absent(); }
bool ColorConfig::is_data(const std::string&) const { absent(); }
std::string ColorConfig::scene_linear() const { absent(); }
bool ColorConfig::is_linear(const std::string&) const { absent(); }
std::string ColorConfig::resolve_display(const std::string&) const { absent(); }
std::string ColorConfig::resolve_view(const std::string&, const std::string&) const { absent(); }
void ColorConfig::to_display(const std::string&, const std::string&, float*, long, int) const { absent(); }
void ColorConfig::convert(const std::string&, const std::string&, float*, long, int, long) const { absent(); }
bool ColorConfig::converts(DataType, int) { return false; }
void ColorConfig::convert(const std::string&, const std::string&, const void*, DataType, void*, DataType, long, int,
                          long) const {
    absent();
}

}  // namespace parvo
