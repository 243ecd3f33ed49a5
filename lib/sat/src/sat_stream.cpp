// Summed-area table files streamed row by row (parvo/sat_stream.h): the storage decisions of
// build_sat (sat_build.cpp: choose_storage, scan_for_fixed_point) for the exact tables, then
// column sums in modular words, one row of prefix sums at a time, into a RowWriter.
#include <parvo/sat_stream.h>

#include "sat_internal.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace parvo {

namespace {

constexpr int kBand = 32;  // rows read at a time

// The band of rows `in` gives next, as an Image (for get_row's conversions).
Image next_band(RowReader& in) {
    ImageSpec s = in.spec();
    s.height = std::min(kBand, s.height - in.next_row());
    Image band(s, in.storage(), Uninitialized{});
    in.read(s.height, band.raw());
    return band;
}

// max |v| over the image, or nullopt when a value is not finite (the in-memory path repairs
// or refuses it with its own message).
std::optional<double> scan_max_abs(const std::string& input, const ReadOptions& ro) {
    auto in = RowReader::open(input, ro);
    double vmax = 0;
    std::vector<double> row(std::size_t(in->spec().width) * in->spec().channels);
    while (in->next_row() < in->spec().height) {
        const Image band = next_band(*in);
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

// The table's description without its entries, as build_sat would leave it.
detail::SatData describe(const RowReader& in, const StreamedSat& p) {
    detail::SatData d;
    d.w = p.width, d.h = p.height, d.c = p.channels, d.order = 1;
    d.storage = p.storage, d.input = p.input, d.names = in.spec().channel_names;
    d.note = p.note, d.wraps = p.wraps;
    const bool integer = is_integer(p.input);
    if (integer) {
        d.unit = 1.0 / detail::integer_max_code(p.input), d.max_code = detail::integer_max_code(p.input);
    } else {
        const int e = detail::fixed_exponent(p.width, p.height, p.vmax, 1, detail::word_bits(p.storage));
        d.lossless = p.input == DataType::half && e >= 24;
        d.unit = std::ldexp(1.0, -e);
        d.max_code = std::max(1.0, std::round(std::ldexp(p.vmax, e)));
        d.is_signed = true;
    }
    d.strips = strip_count(p.width, p.height, p.channels, integer ? type_size(p.input) : 8);
    d.offset.assign(std::size_t(p.channels), 0.0);
    d.abs_sum.assign(std::size_t(p.channels), 0.0);
    d.max_abs.assign(std::size_t(p.channels), 0.0);
    return d;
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

}  // namespace

std::optional<StreamedSat> plan_streamed_sat(const std::string& input, const ReadOptions& ro, const SatOptions& opt,
                                             const std::string& output) {
    if (opt.order != 1 || opt.texture_values) return std::nullopt;
    auto in = RowReader::open(input, ro);
    StreamedSat p;
    p.width = in->spec().width, p.height = in->spec().height, p.channels = in->spec().channels;
    p.channel_names = in->spec().channel_names;
    p.input = in->storage();
    const bool automatic = opt.storage == SatStorage::automatic;
    p.storage = automatic ? default_storage(in->spec(), p.input, 1) : opt.storage;
    p.note = automatic ? "chosen by input type" : "requested";
    if (is_integer(p.input) && detail::is_exact(p.storage)) {
        const double top = detail::integer_max_code(p.input);
        const int bits = exact_bits_needed(p.width, p.height, top, 1, false), have = detail::word_bits(p.storage);
        p.wraps = bits > have;
        if (p.wraps)
            p.note += fmt::format("; boxes over {} texels wrap ({} bits would hold every box)",
                                  std::uint64_t(std::ldexp(1.0, have) / top), bits);
    } else if (!is_integer(p.input) && (detail::is_exact(p.storage) || (automatic && p.input == DataType::half))) {
        const auto vmax = scan_max_abs(input, ro);
        if (!vmax) return std::nullopt;
        p.vmax = *vmax;
        if (automatic && p.input == DataType::half) {
            if (detail::fixed_exponent(p.width, p.height, p.vmax, 1, 64) < 24) return std::nullopt;  // float64
            p.storage = SatStorage::exact64;
            p.note = "half input: exact in fixed point (every half value is a multiple of 2^-24)";
        }
    }
    if (!detail::is_exact(p.storage)) return std::nullopt;
    const detail::SatData d = describe(*in, p);
    p.entry_error = d.is_signed && !d.lossless ? 0.5 * d.unit * d.w * d.h : 0.0;  // as Sat::entry_error
    p.max_exact_area = d.max_exact_area();
    p.unit = d.unit;
    const double row = double(p.width) * p.channels;
    p.table_bytes = std::size_t(double(p.width + 1) * (p.height + 1) * p.channels * detail::word_size(p.storage));
    WriteOptions wo;
    wo.type = DataType::uint32;
    wo.format = "exr";
    const auto writer = row_writer_bytes(output, detail::sat_file_spec(d, {}), DataType::uint32, wo);
    p.working_bytes = std::size_t(row * (kBand * 8.0 + 2.0 * detail::word_size(p.storage)) +
                                  double(in->working_bytes()) + double(writer.value_or(p.table_bytes)));
    return p;
}

void write_streamed_sat(const std::string& input, const ReadOptions& ro, const StreamedSat& p,
                        const std::string& output, const std::map<std::string, std::string>& metadata) {
    if (output != "-" && file_extension(output) != "exr")
        throw UsageError(output + ": summed-area tables are written as OpenEXR (.exr): other formats drop "
                                  "the channel names and the layout attribute");
    auto in = RowReader::open(input, ro);
    const detail::SatData d = describe(*in, p);
    const ImageSpec spec = detail::sat_file_spec(d, metadata);
    WriteOptions wo;
    wo.type = DataType::uint32;
    wo.format = "exr";
    auto out = RowWriter::create(output, spec, DataType::uint32, wo);
    const double inv_unit = 1.0 / d.unit;
    detail::with_word(p.storage, [&]<class W>() {
        if constexpr (!std::is_floating_point_v<W>) {
            std::vector<W> col(std::size_t(p.width) * p.channels, W(0));
            std::vector<double> tmp(col.size());
            while (in->next_row() < p.height) {
                const Image band = next_band(*in);
                for (int y = 0; y < band.height(); ++y) {
                    add_row(band, y, inv_unit, tmp, col.data(), p.channels);
                    out->write(1, col.data());
                }
            }
        }
    });
    out->close();
}

}  // namespace parvo
