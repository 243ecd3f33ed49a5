// mkmip, mknormal and mksat as batch tools: predicted peaks and one file's run (parvo/batch_tools.h).
#include <parvo/batch_tools.h>

#include <parvo/levels.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace parvo {

namespace {

struct Size {
    double pixels = 0, channels = 0, in_bytes = 0;
    DataType type = DataType::float32;
};

Size header_size(const ImageSpec& spec) {
    Size s;
    s.pixels = double(spec.width) * spec.height;
    s.channels = spec.channels;
    s.type = spec.original_type;
    s.in_bytes = s.pixels * s.channels * double(type_size(s.type));
    return s;
}

constexpr double kFile = 2.0 * 1048576;  // one file's own buffers: its reader's and writer's bands

// A UDIM set's tiles end at the same level: the coarsest the set's smallest tile reaches.
std::map<std::string, int> set_coarsest(const std::vector<FileJob>& jobs, const MakeTextureOptions& o) {
    std::map<std::string, int> coarsest;
    if (o.pyramid.coarsest >= 0) return coarsest;
    for (const FileJob& j : jobs) {
        if (j.set.empty()) continue;
        try {
            const ImageInfo info = probe_image(j.input, o.read);
            const int n = int(mip_sizes(info.spec.width, info.spec.height, o.pyramid.rounding).size()) - 1;
            auto [it, fresh] = coarsest.emplace(j.set, n);
            if (!fresh) it->second = std::min(it->second, n);
        } catch (const Error&) {
            // that tile fails on its own
        }
    }
    return coarsest;
}

}  // namespace

std::size_t predict_mkmip(const std::string& input, const std::string& output, const MakeTextureOptions& o) {
    return predict_mkmip(probe_image(input, o.read).spec, output, o);
}

std::size_t predict_mkmip(const ImageSpec& input, const std::string& output, const MakeTextureOptions& o) {
    const Size s = header_size(input);
    const double in = double(type_size(s.type));
    double level = o.write.type ? double(type_size(*o.write.type)) : in;
    if (s.type == DataType::half && file_extension(output) != "exr") level = 4;
    // band: the resampler's rows and the float level, per pixel; a direct build without a
    // sharpened copy or an alpha scale encodes its rows as they come, holding no float level.
    const bool float_level = cascades(o.pyramid) || o.pyramid.sharpen > 0 || o.pyramid.coverage_alpha;
    double c = s.channels, extra = 0, band = (float_level ? 1.5 : 0.5) * c;
    if (o.bumpslopes) c = 6, level = 4, extra = 8, band = 0;  // float heights and a gradient
    if (o.normal_map) c = 4, level = std::max(level, 4.0);
    // An input in the levels' type becomes level 0; a converted one is held beside the chain.
    const bool converted = o.bumpslopes || o.normal_map || level != in;
    // The chain: 4/3 of level 0 (4× for RIP), less when it stops at a coarsest level; level 0
    // alone needs no resampler rows, only the writer's (kFile).
    double levels = 4.0 / 3.0;
    if (o.pyramid.coarsest >= 0) {
        levels = 0;
        for (int l = 0; l <= o.pyramid.coarsest; ++l) levels += std::pow(0.25, l);
        if (o.pyramid.coarsest == 0) band = 0;
    }
    const double chain = c * level * (o.write.layout == Layout::rip ? 4.0 : levels);
    double peak = s.pixels * ((converted ? s.in_bytes / s.pixels : 0) + extra + chain + band) + kFile;
    if (o.measure) peak += s.pixels * (c * level * 4.0 / 3.0 + c * 8);  // the other construction, a double reference
    return std::size_t(peak);
}

std::size_t predict_mknormal(const std::string& input, const MakeNormalOptions& o) {
    return predict_mknormal(probe_image(input, o.read).spec, o);
}

std::size_t predict_mknormal(const ImageSpec& input, const MakeNormalOptions& o) {
    const Size s = header_size(input);
    const double out = o.normal.output == NormalOutput::bumpslopes ? 6 * 2 : 3 * 2;  // written in half-size bands
    return std::size_t(s.in_bytes + s.pixels * (4 + out) + kFile);  // + the float heights
}

std::size_t predict_mksat(const std::string& input, const MakeSatOptions& o) {
    return predict_mksat(probe_image(input, o.read).spec, o);
}

std::size_t predict_mksat(const ImageSpec& input, const MakeSatOptions& o) {
    const Size s = header_size(input);
    // Order 1 of 8-bit or float input (or texture values) fits 4-byte entries (exact32, float32);
    // half, 16-bit and higher orders take 8.
    const bool wide = s.type == DataType::half || s.type == DataType::float64 ||
                      (s.type == DataType::uint16 && !o.sat.texture_values);
    const double entry = o.sat.order > 1 || wide ? 8 : 4;
    const double table = s.pixels * s.channels * entry * std::max(1, o.sat.order);
    const double values = o.sat.texture_values ? s.pixels * 4 * 4 : 0;
    return std::size_t(s.in_bytes + table + values + kFile);
}

BatchTool mkmip_batch(const MakeTextureOptions& o, const std::string& options, const std::vector<FileJob>& jobs,
                      bool udim_seams) {
    if (udim_seams && std::none_of(jobs.begin(), jobs.end(), [](const FileJob& j) { return !j.set.empty(); }))
        throw UsageError("filtering across UDIM tiles needs a UDIM set among the inputs");
    const std::map<std::string, int> coarsest = set_coarsest(jobs, o);
    BatchTool t;
    t.tool = "mkmip", t.options = options;
    t.predict = [o](const FileJob& j) { return predict_mkmip(j.input, j.output, o); };
    t.run = [o, coarsest](const FileJob& j, const std::string& key) {
        MakeTextureOptions f = o;
        f.pyramid.progress = nullptr;
        f.build_key = key;
        if (auto it = coarsest.find(j.set); it != coarsest.end()) f.pyramid.coarsest = it->second;
        return run_mkmip(j.input, j.output, f);
    };
    if (udim_seams)
        t.run_set = [o](const std::vector<FileJob>& tiles, const std::vector<std::string>& keys) {
            return run_mkmip_udim(tiles, o, keys);
        };
    return t;
}

namespace {

// A tool whose files all run alike: `predict` and `job` with a copy of the options carrying the key.
template <class Options, class Job>
BatchTool plain_batch(const char* name, const Options& o, const std::string& options,
                      std::size_t (*predict)(const std::string&, const Options&), Job job) {
    BatchTool t;
    t.tool = name, t.options = options;
    t.predict = [o, predict](const FileJob& j) { return predict(j.input, o); };
    t.run = [o, job](const FileJob& j, const std::string& key) {
        Options f = o;
        f.build_key = key;
        return job(j.input, j.output, f);
    };
    return t;
}

}  // namespace

BatchTool mknormal_batch(const MakeNormalOptions& o, const std::string& options) {
    return plain_batch("mknormal", o, options, &predict_mknormal, &run_mknormal);
}

BatchTool mksat_batch(const MakeSatOptions& o, const std::string& options) {
    MakeSatOptions quiet = o;
    quiet.sat.progress = nullptr;
    return plain_batch("mksat", quiet, options, &predict_mksat, &run_mksat);
}

}  // namespace parvo
