// mkmip streamed: the input read in bands (RowReader), twice: first for the hints the file
// carries (average and constant colour, fingerprint; an OpenEXR header holds them before any
// pixel), then for the levels, built by stream_mip and written by stream_mip_file as their tile
// rows complete. An integer input into a MIP TIFF is read once (one_pass): the hints are
// measured on the build's bands and given late, before level 0's directory is written.
#include "mkmip_internal.h"

#include <parvo/batch_tools.h>
#include <parvo/build_key.h>
#include <parvo/pyramid_stream.h>
#include <parvo/report.h>
#include <parvo/stopwatch.h>
#include <parvo/stream.h>

#include <fmt/format.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>

namespace parvo {

namespace {

// What of the job needs the whole image ("" when nothing does), in the words of the feature.
std::string job_blocker(const MakeTextureOptions& o) {
    if (o.write.layout != Layout::mip) return std::string("the ") + std::string(to_string(o.write.layout)) + " layout";
    if (o.normal_map) return "a normal map";
    if (o.bumpslopes) return "bump slopes";
    if (o.latlong) return "a lat-long map";
    if (o.color) return "a colour conversion through a config";
    if (o.shape.constant || o.shape.opaque || o.shape.monochrome) return "constant, opaque or monochrome detection";
    if (o.shape.channels > 0 || !o.shape.names.empty()) return "a channel count or names";
    if (o.region) return "a region";
    if (o.full_size) return "a place in a larger chain";
    if (o.prman || o.prman_metadata) return "PRMan's layout";
    if (!o.compare_with.empty()) return "a comparison with another pyramid";
    return "";
}

Image band_of(const ImageSpec& spec, DataType storage, int n) {
    ImageSpec s = spec;
    s.height = n;
    return Image(s, storage, Uninitialized{});
}

// The first pass: the hints, stamped into `spec` as prepare_source stamps the image. Bands are
// read in order and measured on other threads, kInFlight at most.
constexpr int kBlock = 256, kInFlight = 3;  // pixel_fingerprint's block

// What pass 1 measures for pass 2: build_mip's checks of its source (filters_in_double, non-finite).
struct Level0 {
    double max_abs = 0;
    NonFinite nonfinite;
};

Json scan_source(const std::string& input, const ReadOptions& ro, const MakeTextureOptions& o, ImageSpec& spec,
                 Level0& level0) {
    auto in = RowReader::open(input, ro);
    const int h = in->spec().height, n = (h + kBlock - 1) / kBlock;
    SourceScan scan(in->spec().channels, n);
    std::vector<Image> bands(kInFlight);
    std::unique_ptr<tbb::task_group[]> busy(new tbb::task_group[kInFlight]);  // one per band buffer
    auto wait_all = [&] {
        for (int k = 0; k < kInFlight; ++k) busy[k].wait();
    };
    try {
        for (int i = 0; i < n; ++i) {
            const int k = i % kInFlight;
            busy[k].wait();  // the buffer's last band is measured
            bands[std::size_t(k)] = band_of(in->spec(), in->storage(), std::min(kBlock, h - in->next_row()));
            in->read(bands[std::size_t(k)].height(), bands[std::size_t(k)].raw());
            busy[k].run([&scan, &bands, &o, i, k] { scan.band(i, bands[std::size_t(k)], o.fingerprint); });
        }
    } catch (...) {
        try {
            wait_all();
        } catch (...) {
        }
        throw;
    }
    wait_all();
    level0 = {scan.max_abs(), scan.nonfinite()};
    return scan.finish(spec, o);
}

// The single pass: integer input (no value needs more than the first pass's float sums hold)
// into a MIP TIFF, whose level 0 directory is written after its tiles, so the hints can come late.
bool one_pass(DataType storage, const std::string& output) {
    const std::string ext = file_extension(output);
    return is_integer(storage) && (ext == "tx" || ext == "tif" || ext == "tiff");
}

// scan_source's measures on the rows as the build reads them: re-chunked into its 256-row blocks
// (bands of any height, in order), each measured on another thread, kInFlight at most.
class LateScan {
public:
    LateScan(const ImageSpec& spec, DataType storage, bool fingerprint)
        : spec_(spec), storage_(storage), fingerprint_(fingerprint),
          scan_(spec.channels, (spec.height + kBlock - 1) / kBlock), blocks_(kInFlight), busy_(new tbb::task_group[kInFlight]) {}
    ~LateScan() {
        try {
            wait_all();
        } catch (...) {  // already failing
        }
    }
    void add(const Image& rows) {
        for (int y = 0; y < rows.height();) {
            const int k = next_ % kInFlight;
            if (filled_ == 0) {
                busy_[k].wait();  // the buffer's last block is measured
                blocks_[std::size_t(k)] = band_of(spec_, storage_, std::min(kBlock, spec_.height - next_ * kBlock));
            }
            Image& b = blocks_[std::size_t(k)];
            const int n = std::min(rows.height() - y, b.height() - filled_);
            std::memcpy(b.row<unsigned char>(filled_), rows.row<unsigned char>(y), b.row_bytes() * std::size_t(n));
            filled_ += n, y += n;
            if (filled_ < b.height()) continue;
            busy_[k].run([this, i = next_, &b] { scan_.band(i, b, fingerprint_); });
            ++next_, filled_ = 0;
        }
    }
    Json finish(ImageSpec& spec, const MakeTextureOptions& o) {
        wait_all();
        return scan_.finish(spec, o);
    }

private:
    void wait_all() {
        for (int k = 0; k < kInFlight; ++k) busy_[k].wait();
    }
    ImageSpec spec_;
    DataType storage_;
    bool fingerprint_;
    SourceScan scan_;
    std::vector<Image> blocks_;
    std::unique_ptr<tbb::task_group[]> busy_;
    int next_ = 0, filled_ = 0;
};

// The report's levels: sizes only (a streamed level's rows are built as level 0's arrive).
Json level_sizes_json(const ImageSpec& spec, const PyramidOptions& po) {
    Json levels = Json::array();
    const auto sizes = mip_sizes(spec.width, spec.height, po.rounding);
    const int last = po.coarsest < 0 ? int(sizes.size()) - 1 : std::min(po.coarsest, int(sizes.size()) - 1);
    for (int k = 0; k <= last; ++k)
        levels.push_back({{"level", k}, {"width", sizes[std::size_t(k)].first}, {"height", sizes[std::size_t(k)].second},
                          {"seconds", 0.0}});
    return levels;
}

}  // namespace

std::optional<JobResult> run_mkmip_streamed(const std::string& input, const std::string& output,
                                            const MakeTextureOptions& o) {
    if (o.streaming == Streaming::off) return {};
    const bool on = o.streaming == Streaming::on;
    auto refuse = [&](const std::string& why) -> std::optional<JobResult> {
        if (on) throw UsageError(input + ": " + why + " needs the whole image, which streaming does not hold");
        return {};
    };
    if (const std::string b = job_blocker(o); !b.empty()) return refuse(b);
    ReadOptions ro = o.read;
    ro.max_memory = SIZE_MAX;  // the readers hold bands: the streamed working set is checked below
    ImageSpec spec = probe_image(input, ro).spec;
    const DataType storage = o.read.keep_storage ? spec.original_type : DataType::float32;
    PyramidOptions po = level_options(storage, output, o, true);
    ImageSpec hinted = spec;
    hinted.metadata["oiio:AverageColor"] = "";  // what the first pass adds
    if (const std::string b = mip_file_stream_blocker(output, hinted, po, o.write); !b.empty()) return refuse(b);
    const std::size_t memory = predict_mkmip(spec, output, o);
    const std::size_t cap = o.read.max_memory;
    if (!streams(o.streaming, double(memory), cap)) return {};
    Stopwatch total, sw;
    auto in = RowReader::open(input, ro);
    in = read_ahead(std::move(in));
    po = level_options(in->storage(), output, o, true);  // the type rows come in, as read_image keeps it
    // pass 2's reader and pipeline; pass 1's band of 256 rows (and its reader, as big as pass 2's)
    const bool single = one_pass(in->storage(), output);
    auto working_set = [&](double max_abs) {
        return (single ? 1 : 2) * in->working_bytes() + mip_file_stream_bytes(spec, in->storage(), po, o.write, max_abs) +
               std::size_t(kInFlight) * std::size_t(std::min(kBlock, spec.height)) * in->row_bytes();
    };
    std::size_t streamed = working_set(0);
    require_memory(input, double(streamed), cap, "streaming");
    Json rep;
    rep["input"] = input_json(input, spec);
    spec.metadata.erase("parvo:colorspace");  // as the in-memory path: the input's records are not the output's
    erase_build_key(spec);
    Level0 level0;
    std::optional<LateScan> late;
    if (single) {
        late.emplace(in->spec(), in->storage(), o.fingerprint);
        stamp_placeholder_hints(spec, o);  // the hints come with the last row
    } else {
        rep["source"] = scan_source(input, ro, o, spec, level0);
        if (level0.nonfinite.count) throw Error(input, nonfinite_refusal(level0.nonfinite, spec));
        if (filters_in_double(level0.max_abs)) {  // the levels' rows in double: twice the bytes
            streamed = working_set(level0.max_abs);
            require_memory(input, double(streamed), cap, "streaming");
        }
    }
    const double read_s = sw.seconds();
    rep["settings"] = settings_json(po, o);
    stamp_build_key(spec, o.build_key, output);
    sw.reset();
    try {
        stream_mip_file(
            output, spec, in->storage(),
            [&](int, Image& band) {
                in->read(band.height(), band.raw());
                if (late) late->add(band);
            },
            po, o.file_wrap ? *o.file_wrap : po.wrap, o.write, level0.max_abs,
            late ? LateMetadata([&](ImageSpec& s) { rep["source"] = late->finish(s, o); }) : LateMetadata());
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {
        throw Error(input, e);
    }
    const double build_s = sw.seconds();
    rep["source"]["seconds"] = read_s;  // the first pass (none in one pass: measured within the build)
    rep["levels"] = level_sizes_json(spec, po);
    rep["output"] = output;
    rep["seconds"] = {{"read", read_s}, {"build", build_s}, {"write", 0.0}, {"total", total.seconds()}};
    rep["peak_mib"] = peak_memory_mib();
    rep["streamed"] = true;
    rep["working_set_bytes"] = streamed;
    JobResult res;
    res.report = std::move(rep);
    return res;
}

}  // namespace parvo
