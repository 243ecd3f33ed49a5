// ColorConfig through OpenColorIO 2 (CMake PARVO_OCIO=ON).
#include <parvo/error.h>
#include <parvo/ocio.h>

#include "ocio_names.h"

#include <OpenColorIO/OpenColorIO.h>

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

namespace OCIO = OCIO_NAMESPACE;

namespace parvo {

struct ColorConfig::Impl {
    OCIO::ConstConfigRcPtr config;
    mutable std::mutex mutex;
    mutable std::map<std::pair<std::string, std::string>, OCIO::ConstCPUProcessorRcPtr> processors;
};

bool ColorConfig::available() { return true; }

std::shared_ptr<const ColorConfig> ColorConfig::open(const std::string& path) {
    std::string file = path;
    if (file.empty()) {
        const char* env = std::getenv("OCIO");
        if (!env || !*env) throw UsageError("no OpenColorIO config: name one, or set $OCIO");
        file = env;
    }
    if (!std::ifstream(file)) throw Error(file, "cannot read the OpenColorIO config");
    auto impl = std::make_shared<Impl>();
    try {
        impl->config = OCIO::Config::CreateFromFile(file.c_str());
        impl->config->validate();
    } catch (const OCIO::Exception& e) {
        throw Error(file, std::string("not a valid OpenColorIO config: ") + e.what());
    }
    return std::make_shared<const ColorConfig>(file, impl);
}

std::vector<std::string> ColorConfig::spaces() const {
    std::vector<std::string> out;
    const auto& c = *impl_->config;
    for (int i = 0; i < c.getNumColorSpaces(); ++i) out.emplace_back(c.getColorSpaceNameByIndex(i));
    return out;
}

std::string ColorConfig::resolve(const std::string& name) const {
    const auto& c = *impl_->config;
    if (auto cs = c.getColorSpace(name.c_str())) return cs->getName();  // names, aliases, roles
    std::vector<std::string> known = spaces();
    for (int i = 0; i < c.getNumRoles(); ++i) known.emplace_back(c.getRoleName(i));
    throw UsageError(fmt::format("'{}' is no colour space or role of {}{}", name, path_, detail::close_matches(name, known)));
}

bool ColorConfig::is_data(const std::string& space) const {
    auto cs = impl_->config->getColorSpace(space.c_str());
    return cs && cs->isData();
}

std::string ColorConfig::scene_linear() const {
    auto cs = impl_->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!cs) throw Error(path_, "the config has no scene_linear role to filter in");
    return cs->getName();
}

bool ColorConfig::is_linear(const std::string& space) const {
    auto cs = impl_->config->getColorSpace(space.c_str());
    return cs && (std::string(cs->getEncoding()) == "scene-linear" || cs->getName() == scene_linear());
}

namespace {

// The cached processor of `key`, made by `make` the first time.
template <class Make>
OCIO::ConstCPUProcessorRcPtr processor(const ColorConfig::Impl& impl, const std::string& path,
                                       const std::pair<std::string, std::string>& key, const Make& make,
                                       OCIO::BitDepth in = OCIO::BIT_DEPTH_F32, OCIO::BitDepth out = OCIO::BIT_DEPTH_F32) {
    std::lock_guard<std::mutex> lock(impl.mutex);
    auto& p = impl.processors[{key.first + '\n' + std::to_string(int(in)), key.second + '\n' + std::to_string(int(out))}];
    if (!p) {
        try {
            p = make()->getOptimizedCPUProcessor(in, out, OCIO::OPTIMIZATION_DEFAULT);
        } catch (const OCIO::Exception& e) {
            throw Error(path, fmt::format("no conversion from '{}' to '{}': {}", key.first, key.second, e.what()));
        }
    }
    return p;
}

void apply(const OCIO::ConstCPUProcessorRcPtr& p, float* pixels, long n, int channels, long rows) {
    const std::ptrdiff_t f = sizeof(float);
    if (channels >= 3) {
        OCIO::PackedImageDesc d(pixels, n, rows, 3, OCIO::BIT_DEPTH_F32, f, f * channels, f * channels * n);
        p->apply(d);
        return;
    }
    n *= rows;
    std::vector<float> rgb(std::size_t(n) * 3);  // grey: R = G = B, keep R
    for (long i = 0; i < n; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = pixels[i * channels];
    OCIO::PackedImageDesc d(rgb.data(), n, 1, 3);
    p->apply(d);
    for (long i = 0; i < n; ++i) pixels[i * channels] = rgb[3 * i];
}

}  // namespace

void ColorConfig::convert(const std::string& from, const std::string& to, float* pixels, long n, int channels,
                          long rows) const {
    if (from == to) return;
    if (is_data(from) != is_data(to))
        throw UsageError(fmt::format("'{}' to '{}': a data space and a colour space do not convert ({})", from, to, path_));
    const auto p = processor(*impl_, path_, {from, to}, [&] { return impl_->config->getProcessor(from.c_str(), to.c_str()); });
    if (n > 0) apply(p, pixels, n, channels, rows);
}

namespace {

OCIO::BitDepth bit_depth(DataType t) {
    switch (t) {
    case DataType::uint8: return OCIO::BIT_DEPTH_UINT8;
    case DataType::uint16: return OCIO::BIT_DEPTH_UINT16;
    case DataType::half: return OCIO::BIT_DEPTH_F16;
    case DataType::float32: return OCIO::BIT_DEPTH_F32;
    default: return OCIO::BIT_DEPTH_UNKNOWN;
    }
}

}  // namespace

bool ColorConfig::converts(DataType t, int channels) {
    return bit_depth(t) != OCIO::BIT_DEPTH_UNKNOWN && (channels == 3 || channels == 4);
}

void ColorConfig::convert(const std::string& from, const std::string& to, const void* in, DataType in_type, void* out,
                          DataType out_type, long n, int channels, long rows) const {
    if (!converts(in_type, channels) || !converts(out_type, channels))
        throw Error(fmt::format("no OpenColorIO conversion of {} channels of {} to {}", channels, to_string(in_type),
                                to_string(out_type)));
    if (is_data(from) != is_data(to))
        throw UsageError(fmt::format("'{}' to '{}': a data space and a colour space do not convert ({})", from, to, path_));
    const auto bi = bit_depth(in_type), bo = bit_depth(out_type);
    const auto p = processor(
        *impl_, path_, {from, to}, [&] { return impl_->config->getProcessor(from.c_str(), to.c_str()); }, bi, bo);
    if (n <= 0) return;
    OCIO::PackedImageDesc src(const_cast<void*>(in), n, rows, channels, bi, OCIO::AutoStride, OCIO::AutoStride,
                              OCIO::AutoStride);
    OCIO::PackedImageDesc dst(out, n, rows, channels, bo, OCIO::AutoStride, OCIO::AutoStride, OCIO::AutoStride);
    p->apply(src, dst);
}

std::string ColorConfig::resolve_display(const std::string& display) const {
    const auto& c = *impl_->config;
    if (display.empty()) return c.getDefaultDisplay();
    std::vector<std::string> known;
    for (int i = 0; i < c.getNumDisplays(); ++i) {
        known.emplace_back(c.getDisplay(i));
        if (known.back() == display) return display;
    }
    throw UsageError(fmt::format("'{}' is no display of {}{}", display, path_, detail::close_matches(display, known)));
}

std::string ColorConfig::resolve_view(const std::string& display, const std::string& view) const {
    const auto& c = *impl_->config;
    if (view.empty()) return c.getDefaultView(display.c_str());
    std::vector<std::string> known;
    for (int i = 0; i < c.getNumViews(display.c_str()); ++i) {
        known.emplace_back(c.getView(display.c_str(), i));
        if (known.back() == view) return view;
    }
    throw UsageError(fmt::format("'{}' is no view of display '{}' in {}{}", view, display, path_,
                                 detail::close_matches(view, known)));
}

void ColorConfig::to_display(const std::string& display, const std::string& view, float* pixels, long n,
                             int channels) const {
    const auto p = processor(*impl_, path_, {"display " + display, view}, [&] {
        auto t = OCIO::DisplayViewTransform::Create();
        t->setSrc(OCIO::ROLE_SCENE_LINEAR);
        t->setDisplay(display.c_str());
        t->setView(view.c_str());
        return impl_->config->getProcessor(t);
    });
    if (n > 0) apply(p, pixels, n, channels, 1);
}

}  // namespace parvo
