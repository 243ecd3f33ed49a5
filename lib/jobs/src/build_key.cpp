// Build keys: what an output was made from, recorded in it (parvo/build_key.h).
#include <parvo/build_key.h>

#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/report.h>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include <fcntl.h>
#include <unistd.h>

namespace parvo {

namespace fs = std::filesystem;

namespace {

constexpr const char* kAttribute = "parvo:build_key";

std::string hex(XXH128_hash_t h) { return fmt::format("{:016x}{:016x}", h.high64, h.low64); }

bool tiff_name(const std::string& output) {
    const std::string e = file_extension(output);
    return e == "tif" || e == "tiff" || e == "tx";
}

// `desc` without its "parvo:build_key=..." word.
std::string without_key_word(const std::string& desc) {
    const std::string word = std::string(kAttribute) + "=";
    const std::size_t at = desc.find(word);
    if (at == std::string::npos) return desc;
    std::size_t end = desc.find(' ', at);
    std::string s = desc.substr(0, at) + (end == std::string::npos ? "" : desc.substr(end + 1));
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

}  // namespace

std::string BuildKey::digest() const {
    XXH3_state_t* st = XXH3_createState();
    if (!st) throw std::bad_alloc();
    std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> guard(st, XXH3_freeState);
    XXH3_128bits_reset(st);
    auto field = [st](const std::string& s) {  // length-prefixed: no two field lists collide
        const std::uint64_t n = s.size();
        XXH3_128bits_update(st, &n, sizeof n);
        XXH3_128bits_update(st, s.data(), s.size());
    };
    field(tool), field(version), field(options);
    for (const std::string& c : input_checksums) field(c);
    return hex(XXH3_128bits_digest(st));
}

std::string file_checksum(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path, std::strerror(errno));
    std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* f) { ::close(*f), delete f; });
    XXH3_state_t* st = XXH3_createState();
    if (!st) throw std::bad_alloc();
    std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> guard(st, XXH3_freeState);
    XXH3_128bits_reset(st);
    std::vector<char> buf(std::size_t(8) << 20);
    for (;;) {
        const ssize_t n = ::read(fd, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error(path, std::strerror(errno));
        if (n == 0) break;
        XXH3_128bits_update(st, buf.data(), std::size_t(n));
    }
    return hex(XXH3_128bits_digest(st));
}

BuildKey make_build_key(const std::string& tool, const std::string& options, const std::vector<std::string>& inputs) {
    BuildKey k{tool, version_string(), options, {}};
    for (const std::string& in : inputs) k.input_checksums.push_back(file_checksum(in));
    return k;
}

void erase_build_key(ImageSpec& spec) {
    spec.metadata.erase(kAttribute);
    if (auto it = spec.metadata.find("ImageDescription"); it != spec.metadata.end()) {
        it->second = without_key_word(it->second);
        if (it->second.empty()) spec.metadata.erase(it);
    }
}

void stamp_build_key(ImageSpec& spec, const std::string& digest, const std::string& output) {
    erase_build_key(spec);
    if (digest.empty()) return;
    spec.metadata[kAttribute] = digest;
    if (!tiff_name(output)) return;
    std::string& d = spec.metadata["ImageDescription"];  // texfile's MIP writer adds the word itself
    d += (d.empty() ? "" : " ") + std::string(kAttribute) + "=" + digest;
}

std::string recorded_build_key(const ImageSpec& spec) {
    if (auto it = spec.metadata.find(kAttribute); it != spec.metadata.end()) return it->second;
    auto d = spec.metadata.find("ImageDescription");
    if (d == spec.metadata.end()) return "";
    const std::string word = std::string(kAttribute) + "=";
    const std::size_t at = d->second.find(word);
    if (at == std::string::npos) return "";
    const std::size_t from = at + word.size();
    return d->second.substr(from, d->second.find(' ', from) - from);
}

bool up_to_date(const std::string& output, const std::vector<std::string>& inputs, const std::string& digest) {
    std::error_code ec;
    if (output == "-" || !fs::is_regular_file(output, ec)) return false;
    const auto made = fs::last_write_time(output, ec);
    if (ec) return false;
    for (const std::string& in : inputs) {
        const auto t = fs::last_write_time(in, ec);
        if (ec || !(made > t)) return false;
    }
    try {
        return recorded_build_key(probe_image(output).spec) == digest;
    } catch (const Error&) {
        return false;  // unreadable or damaged: rebuild it
    }
}

}  // namespace parvo
