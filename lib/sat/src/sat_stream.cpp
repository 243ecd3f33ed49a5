// Summed-area table files streamed row by row (parvo/sat_stream.h): the storage decisions of
// build_sat (sat_build.cpp: choose_storage, scan_for_fixed_point, build_until_sound), then exact
// tables as column sums in modular words (orders 2 and 3: one more row of sums per order), and
// float tables by sat_stream_float.cpp, one row of entries at a time into a RowWriter.
#include <parvo/sat_stream.h>

#include "sat_stream_internal.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace parvo {

namespace {

constexpr int kBand = 32;  // rows read at a time (exact tables)

// max |v| over the values summed, or nullopt when one is not finite (the in-memory path
// repairs or refuses it with its own message).
std::optional<double> scan_max_abs(const std::string& input, const ReadOptions& ro, bool texture) {
    detail::BandSource in(input, ro, texture);
    double vmax = 0;
    std::vector<double> row(std::size_t(in.spec().width) * in.spec().channels);
    while (in.next_row() < in.spec().height) {
        const Image band = in.next(kBand);
        for (int y = 0; y < band.height(); ++y) {
            band.get_row(y, row.data());
            for (double v : row) {
                if (!std::isfinite(v)) return std::nullopt;
                vmax = std::max(vmax, std::abs(v));
            }
        }
    }
    return vmax;
}

// Strips<K>::strip_height's count for input elements of `in_size` bytes (the description
// records it; sat_strips.h).
int strip_count(int w, int h, int c, std::size_t in_size) {
    const std::size_t in_row_bytes = std::max<std::size_t>(1, std::size_t(w) * c * in_size);
    const int sh = std::max(1, std::min(int(std::clamp<std::size_t>((std::size_t(4) << 20) / in_row_bytes, 1, 1024)),
                                        (h + 7) / 8));
    return (h + sh - 1) / sh;
}

DataType summed_type(const StreamedSat& p) { return p.texture ? DataType::float32 : p.input; }

// The table's description without its entries, as build_sat would leave it.
detail::SatData describe(const StreamedSat& p) {
    detail::SatData d;
    d.w = p.width, d.h = p.height, d.c = p.channels, d.order = p.order;
    d.storage = p.storage, d.input = summed_type(p), d.names = p.channel_names;
    d.note = p.note, d.wraps = p.wraps, d.widened = p.widened, d.texture = p.texture;
    d.source = p.texture ? p.source : ColorSpace::raw;
    const bool integer = is_integer(d.input);
    d.offset.assign(std::size_t(p.channels), 0.0);
    d.abs_sum.assign(std::size_t(p.channels), 0.0);
    d.max_abs.assign(std::size_t(p.channels), 0.0);
    if (!detail::is_exact(p.storage)) {
        d.unit = 1, d.max_code = 0, d.is_signed = true, d.strips = p.strips;
        d.offset = p.offset, d.abs_sum = p.abs_sum, d.max_abs = p.max_abs;
    } else if (integer) {
        d.unit = 1.0 / detail::integer_max_code(d.input), d.max_code = detail::integer_max_code(d.input);
        d.strips = strip_count(p.width, p.height, p.channels, type_size(d.input));
    } else {
        const int e = detail::fixed_exponent(p.width, p.height, p.vmax, p.order, detail::word_bits(p.storage));
        d.lossless = d.input == DataType::half && e >= 24;
        d.unit = std::ldexp(1.0, -e);
        d.max_code = std::max(1.0, std::round(std::ldexp(p.vmax, e)));
        d.is_signed = true;
        d.strips = strip_count(p.width, p.height, p.channels, 8);
    }
    return d;
}

// Float storage: the offsets and bounds (two passes); automatic float32 that would overflow
// becomes float64 as build_until_sound does. False where the in-memory path decides.
bool plan_float(const std::string& input, const ReadOptions& ro, bool automatic, StreamedSat& p) {
    auto sums = detail::scan_float(input, ro, p.texture);
    if (!sums) return false;
    p.offset = sums->offset, p.abs_sum = sums->abs_sum, p.max_abs = sums->max_abs, p.strips = sums->strips;
    int bad = -1;
    for (int ch = 0; ch < p.channels; ++ch)
        if (!(p.max_abs[std::size_t(ch)] <= std::numeric_limits<double>::max())) return false;  // float64 overflows
        else if (p.max_abs[std::size_t(ch)] > double(std::numeric_limits<float>::max())) bad = ch;
    if (p.storage == SatStorage::float32 && bad >= 0) {
        if (!automatic) return false;
        p.storage = SatStorage::float64;
        p.widened = true;
        p.note = fmt::format("float32 would overflow (|sum| up to {:.3g} in channel {}): float64 used",
                             p.max_abs[std::size_t(bad)], p.channel_names[std::size_t(bad)]);
    }
    return true;
}

// Storage as build_sat chooses it (and max |v| for fixed point); false where it would not stream.
bool choose_storage(const std::string& input, const ReadOptions& ro, const SatOptions& opt, const ImageSpec& spec,
                    StreamedSat& p) {
    const DataType summed = summed_type(p);
    const bool automatic = opt.storage == SatStorage::automatic;
    p.storage = automatic ? default_storage(spec, summed, p.order) : opt.storage;
    p.note = automatic ? "chosen by input type" : "requested";
    if (p.order > 1 && !detail::is_exact(p.storage)) return false;  // the in-memory usage error
    if (is_integer(summed) && detail::is_exact(p.storage)) {
        const double top = detail::integer_max_code(summed);
        const int bits = exact_bits_needed(p.width, p.height, top, p.order, false), have = detail::word_bits(p.storage);
        if (p.order > 1 && bits > have) return false;  // the in-memory usage error
        p.wraps = bits > have;
        if (p.wraps)
            p.note += fmt::format("; boxes over {} texels wrap ({} bits would hold every box)",
                                  std::uint64_t(std::ldexp(1.0, have) / top), bits);
    } else if (!is_integer(summed) && (detail::is_exact(p.storage) || (automatic && summed == DataType::half))) {
        const auto vmax = scan_max_abs(input, ro, p.texture);
        if (!vmax) return false;
        p.vmax = *vmax;
        if (automatic && summed == DataType::half) {
            const SatStorage exact = p.order == 1 ? SatStorage::exact64 : p.storage;
            if (detail::fixed_exponent(p.width, p.height, p.vmax, p.order, detail::word_bits(exact)) >= 24) {
                p.storage = exact;
                p.note = "half input: exact in fixed point (every half value is a multiple of 2^-24)";
            } else if (p.order == 1) {
                p.storage = SatStorage::float64;
                p.note = "half input too large for exact64 fixed point: float64";
            }
        }
    }
    return detail::is_exact(p.storage) || plan_float(input, ro, automatic, p);
}

// Integer codes of a band row: the samples, or round(v * 2^e) of float input.
template <class W> void add_row(const Image& band, int y, double inv_unit, std::vector<double>& tmp, W* col, int c) {
    const std::size_t n = std::size_t(band.width()) * c;
    std::vector<W> run(std::size_t(c), W(0));
    auto sum = [&](auto code, std::size_t i) {
        run[i % c] += W(code);
        col[i] += run[i % c];
    };
    switch (band.storage()) {
        case DataType::uint8: for (std::size_t i = 0; i < n; ++i) sum(band.row<std::uint8_t>(y)[i], i); return;
        case DataType::uint16: for (std::size_t i = 0; i < n; ++i) sum(band.row<std::uint16_t>(y)[i], i); return;
        case DataType::uint32: for (std::size_t i = 0; i < n; ++i) sum(band.row<std::uint32_t>(y)[i], i); return;
        default:
            band.get_row(y, tmp.data());
            for (std::size_t i = 0; i < n; ++i) sum(std::llrint(tmp[i] * inv_unit), i);
    }
}

// Exact tables: rows[0] the order-1 column sums, rows[k] the order k+1 sums (modular words:
// the order of additions does not matter).
template <class W> void write_exact_rows(detail::BandSource& in, const detail::SatData& d, RowWriter& out) {
    const std::size_t n = std::size_t(d.w) * d.c, c = std::size_t(d.c);
    std::vector<std::vector<W>> rows(std::size_t(d.order), std::vector<W>(n, W(0)));
    std::vector<double> tmp(n);
    std::vector<W> run(c);
    const double inv_unit = 1.0 / d.unit;
    while (in.next_row() < d.h) {
        const Image band = in.next(kBand);
        for (int y = 0; y < band.height(); ++y) {
            add_row(band, y, inv_unit, tmp, rows[0].data(), d.c);
            for (std::size_t k = 1; k < rows.size(); ++k) {
                std::fill(run.begin(), run.end(), W(0));
                for (std::size_t i = 0; i < n; ++i) run[i % c] += rows[k - 1][i], rows[k][i] += run[i % c];
            }
            out.write(1, rows.back().data());
        }
    }
}

}  // namespace

std::optional<StreamedSat> plan_streamed_sat(const std::string& input, const ReadOptions& ro, const SatOptions& opt,
                                             const std::string& output) {
    if (opt.order < 1 || opt.order > 3) return std::nullopt;
    StreamedSat p;
    ImageSpec spec;
    std::size_t reader_bytes = 0;
    {
        const auto in = RowReader::open(input, ro);
        spec = in->spec();
        p.input = in->storage();
        reader_bytes = in->working_bytes();
    }
    p.width = spec.width, p.height = spec.height, p.channels = spec.channels;
    p.channel_names = spec.channel_names;
    p.order = opt.order, p.texture = opt.texture_values, p.source = spec.colorspace;
    if (!choose_storage(input, ro, opt, spec, p)) return std::nullopt;
    const detail::SatData d = describe(p);
    for (int ch = 0; ch < p.channels; ++ch) p.entry_error.push_back(d.entry_error(ch));
    p.max_exact_area = d.max_exact_area();
    p.unit = d.unit;
    const double row = double(p.width) * p.channels, word = double(detail::word_size(p.storage));
    p.table_bytes = std::size_t(double(p.width + 1) * (p.height + 1) * p.channels * word);
    const WriteOptions wo = detail::sat_write_options(output, p.storage);
    const auto writer = row_writer_bytes(output, detail::sat_file_spec(d, {}), *wo.type, wo);
    // Exact: a band of doubles, a row per order and the output row. Float: a strip of input
    // (build_sat's, about 4 MiB), its copy as texture values or doubles, four rows of doubles.
    const double band = detail::is_exact(p.storage)
                            ? row * (kBand * 8.0 + (p.order + 1) * word)
                            : double(detail::float_strip_height(p.width, p.height, p.channels, summed_type(p))) * row *
                                      (double(type_size(p.input)) + (p.texture ? 4.0 : 0.0)) +
                                  row * (4 * 8.0 + word + (summed_type(p) == DataType::float32 ? 0.0 : 8.0));
    p.working_bytes = std::size_t(band + double(reader_bytes) + double(writer.value_or(p.table_bytes)));
    return p;
}

void write_streamed_sat(const std::string& input, const ReadOptions& ro, const StreamedSat& p,
                        const std::string& output, const std::map<std::string, std::string>& metadata) {
    if (output != "-" && file_extension(output) != "exr")
        throw UsageError(output + ": summed-area tables are written as OpenEXR (.exr): other formats drop "
                                  "the channel names and the layout attribute");
    detail::BandSource in(input, ro, p.texture);
    const detail::SatData d = describe(p);
    const ImageSpec spec = detail::sat_file_spec(d, metadata);
    const WriteOptions wo = detail::sat_write_options(output, p.storage);
    auto out = RowWriter::create(output, spec, *wo.type, wo);
    if (!detail::is_exact(p.storage)) {
        detail::write_float_rows(in, p.storage, p.offset, *out);
    } else {
        detail::with_word(p.storage, [&]<class W>() {
            if constexpr (!std::is_floating_point_v<W>) write_exact_rows<W>(in, d, *out);
        });
    }
    out->close();
}

}  // namespace parvo
