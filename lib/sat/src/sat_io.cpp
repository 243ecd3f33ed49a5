// Sat accessors, and tables as OpenEXR files through parvo's io (see sat.h for the layout).
#include "sat_internal.h"

#include <parvo/error.h>
#include <parvo/io.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace parvo {

int Sat::width() const { return d_->w; }
int Sat::height() const { return d_->h; }
int Sat::channels() const { return d_->c; }
int Sat::order() const { return d_->order; }
SatStorage Sat::storage() const { return d_->storage; }
DataType Sat::input_type() const { return d_->input; }
const std::vector<std::string>& Sat::channel_names() const { return d_->names; }
double Sat::offset(int c) const { return d_->offset.at(std::size_t(c)); }
double Sat::unit() const { return d_->unit; }
std::uint64_t Sat::max_exact_area() const { return d_->max_exact_area(); }
std::size_t Sat::repaired() const { return d_->repaired; }
const std::string& Sat::note() const { return d_->note; }
bool Sat::boxes_wrap() const { return d_->wraps; }
bool Sat::widened() const { return d_->widened; }
bool Sat::texture_values() const { return d_->texture; }
ColorSpace Sat::source_colorspace() const { return d_->source; }
std::size_t Sat::table_bytes() const { return d_->table.size(); }
std::size_t Sat::word_bytes() const { return d_->word(); }
std::size_t Sat::nonfinite_entries() const {
    return detail::with_word(d_->storage, [&]<class W>() -> std::size_t {
        std::size_t n = 0;
        if constexpr (std::is_floating_point_v<W>) {
            const W* p = d_->row<W>(0);
            const std::size_t total = d_->row_words() * std::size_t(d_->h + 1);
            for (std::size_t i = 0; i < total; ++i) n += !std::isfinite(p[i]);
        }
        return n;
    });
}
const void* Sat::entry(int x, int y) const {
    return d_->table.data() + (std::size_t(y) * d_->row_words() + std::size_t(x) * d_->c) * d_->word();
}

double Sat::entry_error(int c) const { return d_->entry_error(c); }

double detail::SatData::entry_error(int c) const {
    if (is_exact(storage)) return is_signed && !lossless ? 0.5 * unit * w * h : 0.0;
    double e = accumulation_error(c);
    if (storage == SatStorage::float32) e += 0x1p-24 * max_abs.at(std::size_t(c));
    return e;
}

namespace {

using Json = nlohmann::ordered_json;


std::string word_name(int k, const std::string& ch, int words) {
    return words == 1 ? ch : fmt::format("w{}.{}", k, ch);
}

}  // namespace

WriteOptions detail::sat_write_options(const std::string& path, SatStorage s) {
    WriteOptions wo;
    wo.type = s == SatStorage::float32 ? DataType::float32 : DataType::uint32;
    wo.format = "exr";
    if (path != "-" && s != SatStorage::float32) wo.compression = "pxr24";
    return wo;
}

int detail::words_per_entry(SatStorage s) {
    return s == SatStorage::exact32 || s == SatStorage::float32 ? 1 : int(detail::word_size(s) / 4);
}

ImageSpec detail::sat_file_spec(const SatData& d, const std::map<std::string, std::string>& metadata) {
    const int words = words_per_entry(d.storage);
    ImageSpec s;
    s.width = d.w;
    s.height = d.h;
    s.channels = d.c * words;
    s.data_window = s.display_window = Window{0, 0, d.w, d.h};
    for (int ch = 0; ch < d.c; ++ch)
        for (int k = 0; k < words; ++k) s.channel_names.push_back(word_name(k, d.names[std::size_t(ch)], words));
    s.alpha_channel = -1;
    s.colorspace = ColorSpace::raw;
    s.original_type = d.storage == SatStorage::float32 ? DataType::float32 : DataType::uint32;
    Json j;
    j["format"] = "parvo summed-area table";
    j["version"] = 1;
    j["storage"] = to_string(d.storage);
    j["order"] = d.order;
    j["width"] = d.w;
    j["height"] = d.h;
    j["channels"] = d.names;
    j["input_type"] = to_string(d.input);
    j["unit"] = d.unit;
    j["max_code"] = d.max_code;
    j["signed"] = d.is_signed;
    j["lossless"] = d.lossless;
    j["offset"] = d.offset;
    j["abs_sum"] = d.abs_sum;
    j["max_abs"] = d.max_abs;
    j["strips"] = d.strips;
    j["repaired"] = d.repaired;
    j["note"] = d.note;
    j["values"] = d.texture ? "texture" : "stored";
    j["source_colorspace"] = to_string(d.source);
    j["layout"] = "pixel (x,y) = T(x+1,y+1), the order-fold sum over i<=x, j<=y; no zero border row/column";
    j["words"] = words == 1 ? "one 32-bit word per entry"
                            : "w0 = least significant 32 bits; float64 entries are their IEEE-754 bits";
    s.metadata = metadata;  // the caller's (a build key), then the table's own
    s.metadata["parvo:sat"] = j.dump();
    return s;
}

void write_sat(const std::string& path, const Sat& sat, const std::map<std::string, std::string>& metadata) {
    const auto& d = detail::SatAccess::data(sat);
    if (path != "-" && file_extension(path) != "exr")
        throw UsageError(path + ": summed-area tables are written as OpenEXR (.exr): other formats drop "
                                "the channel names and the layout attribute");
    // The table's rows inside its zero border, written as they are (little-endian words): no copy.
    ImageRows img;
    img.spec = detail::sat_file_spec(d, metadata);
    img.storage = img.spec.original_type;
    const std::size_t bytes = d.word(), stride = d.row_words() * bytes;
    const unsigned char* first = d.table.data() + (d.row_words() + std::size_t(d.c)) * bytes;
    img.row = [first, stride](int y) { return first + std::size_t(y) * stride; };
    write_image(path, img, detail::sat_write_options(path, d.storage));
}

Sat read_sat(const std::string& path, std::size_t max_memory) {
    ReadOptions ro;
    ro.colorspace = ColorSpace::raw;
    if (max_memory > 0) ro.max_memory = max_memory;
    Image img = read_image(path, ro);
    const auto it = img.spec().metadata.find("parvo:sat");
    if (it == img.spec().metadata.end()) throw Error(path, "not a parvo summed-area table (no parvo:sat attribute)");
    Json j;
    auto d = std::make_shared<detail::SatData>();
    try {
        j = Json::parse(it->second);
        d->storage = parse_enum<SatStorage>(j.at("storage").get<std::string>());
        d->order = j.at("order").get<int>();
        d->w = j.at("width").get<int>();
        d->h = j.at("height").get<int>();
        d->names = j.at("channels").get<std::vector<std::string>>();
        d->c = int(d->names.size());
        d->input = parse_enum<DataType>(j.at("input_type").get<std::string>());
        d->unit = j.at("unit").get<double>();
        d->max_code = j.at("max_code").get<double>();
        d->is_signed = j.at("signed").get<bool>();
        d->lossless = j.value("lossless", false);
        d->offset = j.at("offset").get<std::vector<double>>();
        d->abs_sum = j.at("abs_sum").get<std::vector<double>>();
        d->max_abs = j.at("max_abs").get<std::vector<double>>();
        d->strips = j.at("strips").get<int>();
        d->repaired = j.at("repaired").get<std::size_t>();
        d->note = j.at("note").get<std::string>();
        const std::string values = j.value("values", "stored");
        if (values != "stored" && values != "texture") throw std::runtime_error("values is \"" + values + "\"");
        d->texture = values == "texture";
        d->source = parse_enum<ColorSpace>(j.value("source_colorspace", "raw"));
    } catch (const std::exception& e) {
        throw Error(path, std::string("bad parvo:sat attribute: ") + e.what());
    }
    const int words = detail::words_per_entry(d->storage);
    const DataType want = d->storage == SatStorage::float32 ? DataType::float32 : DataType::uint32;
    if (d->storage == SatStorage::automatic || d->w != img.width() || d->h != img.height() ||
        img.channels() != d->c * words || img.storage() != want || d->order < 1 || d->order > 3 ||
        d->offset.size() != std::size_t(d->c) || d->abs_sum.size() != std::size_t(d->c) ||
        d->max_abs.size() != std::size_t(d->c))
        throw Error(path, "parvo:sat attribute does not match the pixels (size, channels or type)");
    // Channels by name: OpenEXR stores them sorted, not in the order written.
    std::vector<int> src(std::size_t(d->c) * words);
    const auto& names = img.spec().channel_names;
    for (int ch = 0; ch < d->c; ++ch)
        for (int k = 0; k < words; ++k) {
            const std::string n = word_name(k, d->names[std::size_t(ch)], words);
            const auto f = std::find(names.begin(), names.end(), n);
            if (f == names.end()) throw Error(path, "channel " + n + " is missing");
            src[std::size_t(ch) * words + k] = int(f - names.begin());
        }
    const std::size_t bytes = d->word();
    d->table = detail::SatBuffer(std::size_t(d->w + 1) * (d->h + 1) * d->c * bytes);
    std::memset(d->table.data(), 0, d->row_words() * bytes);
    const int nc = img.channels();
    for (int y = 0; y <= d->h; ++y) {
        unsigned char* dst = d->table.data() + std::size_t(y) * d->row_words() * bytes;
        std::memset(dst, 0, std::size_t(d->c) * bytes);
        if (y == 0) continue;
        const std::uint32_t* row = img.row<std::uint32_t>(y - 1);  // float bits are copied as words
        for (int x = 0; x < d->w; ++x)
            for (int ch = 0; ch < d->c; ++ch)
                for (int k = 0; k < words; ++k)
                    std::memcpy(dst + ((std::size_t(x) + 1) * d->c + ch) * bytes + std::size_t(k) * 4,
                                row + std::size_t(x) * nc + src[std::size_t(ch) * words + k], 4);
    }
    return detail::SatAccess::make(std::move(d));
}

}  // namespace parvo
