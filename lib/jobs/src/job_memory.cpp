// The predicted peak of each job of a texbuild graph (parvo/job_memory.h).
#include <parvo/job_memory.h>

#include <parvo/batch_tools.h>
#include <parvo/io.h>

#include <algorithm>
#include <functional>
#include <map>
#include <thread>

namespace parvo {

namespace {

constexpr std::size_t kBakeProcessBytes = std::size_t(10) << 20;  // bake-noise reads no image

using Words = std::vector<std::string>;

bool has(const Words& a, const std::string& w) { return std::find(a.begin(), a.end(), w) != a.end(); }

// The value of the first of `names` in `a` ("--x v" or "--x=v"); "" when absent.
std::string value(const Words& a, std::initializer_list<const char*> names) {
    for (std::size_t i = 0; i < a.size(); ++i)
        for (const char* n : names) {
            const std::string name(n);
            if (a[i] == name && i + 1 < a.size()) return a[i + 1];
            if (a[i].rfind(name + "=", 0) == 0) return a[i].substr(name.size() + 1);
        }
    return "";
}

template <class E> std::optional<E> enum_word(const std::string& w) {
    try {
        if (!w.empty()) return parse_enum<E>(w);
    } catch (const UsageError&) {
        // not one of its names: the tool refuses it, the prediction ignores it
    }
    return std::nullopt;
}

DataType type_of_extension(const std::string& file, DataType exr) {
    const std::string e = file_extension(file);
    if (e == "exr") return exr;
    if (e == "hdr" || e == "pfm") return DataType::float32;
    return e == "tif" || e == "tiff" ? DataType::uint16 : DataType::uint8;
}

ImageSpec spec(int w, int h, int c, DataType t) {
    ImageSpec s;
    s.width = w, s.height = h, s.channels = c, s.original_type = t;
    return s;
}

// The shapes of the files the graph makes, as their jobs make them, and of those on disk.
struct Shapes {
    std::map<std::string, ImageSpec> made;
    ImageSpec operator()(const std::string& file) const {
        if (auto it = made.find(file); it != made.end()) return it->second;
        return probe_image(file, {}).spec;
    }
};

std::size_t predict_mkmip_job(const AssetJob& j, const Shapes& shape, int threads) {
    MakeTextureOptions o;
    o.bumpslopes = has(j.args, "--bumpslopes"), o.normal_map = has(j.args, "--normal-map");
    if (auto t = enum_word<DataType>(value(j.args, {"-d", "--type"}))) o.write.type = *t;
    if (auto l = enum_word<Layout>(value(j.args, {"--layout"}))) o.write.layout = *l;
    if (const std::string c = value(j.args, {"--coarsest"}); !c.empty()) o.pyramid.coarsest = std::atoi(c.c_str());
    // What decides whether the build holds a float level (predict_mkmip): the filter and the
    // construction, sharpening, alpha coverage.
    if (auto f = enum_word<Filter>(value(j.args, {"-f", "--filter"}))) o.pyramid.filter = *f;
    if (auto c = enum_word<Construction>(value(j.args, {"--construction"}))) o.pyramid.construction = *c;
    if (const std::string a = value(j.args, {"--sharpen"}); !a.empty()) o.pyramid.sharpen = float(std::atof(a.c_str()));
    if (const std::string a = value(j.args, {"--coverage"}); !a.empty())
        o.pyramid.coverage_alpha = float(std::atof(a.c_str()));
    const std::string out = value(j.args, {"-o", "--output"});
    std::vector<std::size_t> tiles;
    for (const std::string& in : j.inputs) tiles.push_back(predict_mkmip(shape(in), out, o));
    std::sort(tiles.rbegin(), tiles.rend());
    const std::size_t at_once = std::min(tiles.size(), std::size_t(std::max(threads, 1)));
    std::size_t sum = 0;
    for (std::size_t i = 0; i < at_once; ++i) sum += tiles[i];
    // A set's run keeps more (fitted): 4 MiB per further thread (its allocator's arena) and
    // 1 MiB per tile beyond those built at once.
    if (tiles.size() > 1) sum += ((at_once - 1) * 4 + (tiles.size() - at_once)) * (std::size_t(1) << 20);
    return kProcessBytes + sum;
}

std::size_t predict_bake_job(const AssetJob& j, Shapes& shape) {
    const std::string out = j.outputs.at(0), res = value(j.args, {"--resolution"});
    if (res.empty()) return 0;
    const std::size_t x = res.find('x');
    const int w = std::atoi(res.c_str()), h = x == std::string::npos ? w : std::atoi(res.c_str() + x + 1);
    const int level = std::max(0, std::atoi(value(j.args, {"--box-level"}).c_str()));
    const std::string ramp = value(j.args, {"--ramp"});
    const int channels = ramp.empty() || ramp == "none" ? 1 : 3;
    const DataType t = type_of_extension(out, level > 0 ? DataType::float32 : DataType::half);
    shape.made[out] = spec(w >> level, h >> level, channels, t);
    return kBakeProcessBytes + std::size_t(double(w >> level) * (h >> level) * channels * type_size(t));
}

std::size_t predict_one(const AssetJob& j, Shapes& shape, int threads) {
    if (j.tool == "mkmip") return predict_mkmip_job(j, shape, threads);
    if (j.tool == "bake-noise") return predict_bake_job(j, shape);
    if (j.inputs.size() != 1) return 0;
    const ImageSpec in = shape(j.inputs[0]);
    if (j.tool == "mknormal") {
        MakeNormalOptions o;
        if (auto k = enum_word<NormalOutput>(value(j.args, {"--output-kind"}))) o.normal.output = *k;
        shape.made[j.outputs.at(0)] = spec(in.width, in.height, 3, type_of_extension(j.outputs[0], DataType::half));
        return kProcessBytes + predict_mknormal(in, o);
    }
    if (j.tool == "mksat") {
        MakeSatOptions o;
        o.sat.texture_values = has(j.args, "--texture");
        o.sat.order = std::max(1, std::atoi(value(j.args, {"--order"}).c_str()));
        return kProcessBytes + predict_mksat(in, o);
    }
    return 0;  // a tool without a model: unknown
}

}  // namespace

std::vector<std::string> predict_job_memory(AssetGraph& g, int threads) {
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    Shapes shape;
    std::vector<std::string> unread;
    for (AssetJob& j : g.jobs) {
        try {
            j.peak = predict_one(j, shape, threads);
        } catch (const Error& e) {
            j.peak = 0;
            unread.push_back(e.what());
        }
    }
    return unread;
}

}  // namespace parvo
