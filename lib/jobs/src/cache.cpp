// The shared cache of built files (parvo/cache.h).
#include <parvo/cache.h>

#include <parvo/build_key.h>
#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/json.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo {

namespace fs = std::filesystem;

namespace {

bool valid_key(const std::string& key) {
    return key.size() == 32 && std::all_of(key.begin(), key.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

// A name in tmp/ that no other process or thread picks.
std::string tmp_name(const std::string& dir, const std::string& what) {
    static thread_local std::mt19937_64 rng(std::random_device{}());
    return fmt::format("{}/tmp/{}.{}.{:016x}", dir, what, ::getpid(), rng());
}

// `dst` becomes a hard link to `src`, or a copy of it; false when `src` does not exist.
bool place(const std::string& src, const std::string& dst) {
    ::unlink(dst.c_str());
    if (::link(src.c_str(), dst.c_str()) == 0) return true;
    if (errno == ENOENT) return false;
    std::error_code ec;  // another filesystem, or links not allowed: copy
    fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
    if (!ec) return true;
    if (!fs::exists(src)) return false;
    throw Error(dst, "cannot copy " + src + ": " + ec.message());
}

bool touch(const std::string& path) { return ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0) == 0; }

Json read_manifest(const std::string& entry) {
    std::ifstream f(entry + "/manifest.json");
    if (!f) return nullptr;
    try {
        return Json::parse(f);
    } catch (const std::exception&) {
        return Json::object();  // damaged: no "files"
    }
}

struct Listed {
    std::string path, key;
    fs::file_time_type used;
    std::uint64_t bytes = 0;
};

// Every entry with its last use and size (an entry without a manifest counts as oldest).
std::vector<Listed> list_entries(const std::string& dir) {
    std::vector<Listed> out;
    std::error_code ec;
    for (const auto& kk : fs::directory_iterator(dir + "/entries", ec)) {
        std::error_code e2;
        for (const auto& ent : fs::directory_iterator(kk.path(), e2)) {
            Listed l{ent.path().string(), ent.path().filename().string(), fs::file_time_type::min(), 0};
            std::error_code e3;
            const auto t = fs::last_write_time(ent.path() / "manifest.json", e3);
            if (!e3) l.used = t;
            for (const auto& f : fs::directory_iterator(ent.path(), e3))
                if (std::error_code e4; f.path().filename() != "manifest.json" && f.is_regular_file(e4))
                    l.bytes += f.file_size(e4);
            out.push_back(std::move(l));
        }
    }
    return out;
}

}  // namespace

BuildCache::BuildCache(std::string dir, std::uint64_t max_bytes) : dir_(std::move(dir)), max_bytes_(max_bytes) {
    std::error_code ec;
    for (const char* sub : {"/entries", "/tmp"}) {
        fs::create_directories(dir_ + sub, ec);
        if (ec) throw Error(dir_, "cannot create the cache folder: " + ec.message());
    }
}

std::string BuildCache::entry_path(const std::string& key) const {
    if (!valid_key(key)) throw Error(dir_, "not a cache key: '" + printable(key) + "'");
    return dir_ + "/entries/" + key.substr(0, 2) + "/" + key;
}

void BuildCache::remove_entry(const std::string& path) const {
    const std::string gone = tmp_name(dir_, "removed");
    if (::rename(path.c_str(), gone.c_str()) != 0) return;  // already removed by another process
    std::error_code ec;
    fs::remove_all(gone, ec);
}

bool BuildCache::fetch(const std::string& key, const std::vector<std::string>& outputs) const {
    const std::string entry = entry_path(key);
    const Json m = read_manifest(entry);
    if (m.is_null()) return false;
    if (!m.contains("files") || !m["files"].is_array()) {  // damaged
        remove_entry(entry);
        return false;
    }
    if (m["files"].size() != outputs.size()) return false;
    std::vector<std::unique_ptr<AtomicOutput>> temps;
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        temps.push_back(std::make_unique<AtomicOutput>(outputs[i]));
        const std::string& t = temps.back()->path();
        if (!place(fmt::format("{}/{}", entry, i), t)) return false;  // removed meanwhile
        const Json& want = m["files"][i];
        std::error_code ec;
        if (fs::file_size(t, ec) != want.value("size", std::uint64_t(0)) || ec ||
            file_checksum(t) != want.value("xxh3", std::string())) {
            remove_entry(entry);
            return false;
        }
        if (!touch(t)) {  // someone else's inode: serve a copy of our own (never written through the link)
            std::error_code e2;
            fs::copy_file(t, t + ".c", fs::copy_options::overwrite_existing, e2);
            if (!e2) fs::rename(t + ".c", t, e2);
            if (e2) return fs::remove(t + ".c", e2), false;
        }
    }
    for (auto& t : temps) t->commit();
    touch(entry + "/manifest.json");  // the last use, for eviction
    return true;
}

void BuildCache::insert(const std::string& key, const std::vector<std::string>& outputs) const {
    const std::string entry = entry_path(key);
    if (!read_manifest(entry).is_null() && touch(entry + "/manifest.json")) return void(evict(key));
    const std::string tmp = tmp_name(dir_, key);
    fs::create_directory(tmp);
    struct Cleanup {
        std::string p;
        ~Cleanup() {
            std::error_code ec;
            if (!p.empty()) fs::remove_all(p, ec);
        }
    } cleanup{tmp};
    Json files = Json::array();
    for (std::size_t i = 0; i < outputs.size(); ++i) {
        const std::string f = fmt::format("{}/{}", tmp, i);
        if (!place(outputs[i], f)) throw Error(outputs[i], "cannot store it in the cache: " + std::string(std::strerror(ENOENT)));
        files.push_back({{"size", fs::file_size(f)}, {"xxh3", file_checksum(f)}});
    }
    {
        std::ofstream mf(tmp + "/manifest.json");
        mf << Json({{"key", key}, {"files", files}}).dump() << "\n";
        if (!mf) throw Error(tmp, "cannot write the cache manifest");
    }
    fs::create_directories(fs::path(entry).parent_path());
    if (::rename(tmp.c_str(), entry.c_str()) == 0) cleanup.p.clear();
    else if (errno == ENOTEMPTY || errno == EEXIST) {  // another process inserted it first: keep theirs
        if (read_manifest(entry).is_null()) throw Error(entry, "cache entry vanished while inserting");
    } else throw Error(entry, std::string("cannot insert into the cache: ") + std::strerror(errno));
    evict(key);
}

BuildCache::Usage BuildCache::usage() const {
    Usage u;
    for (const Listed& l : list_entries(dir_)) ++u.entries, u.bytes += l.bytes;
    return u;
}

std::size_t BuildCache::evict(const std::string& keep) const {
    const std::string lock = dir_ + "/lock";
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) throw Error(lock, std::strerror(errno));
    std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* f) { ::close(*f), delete f; });
    while (::flock(fd, LOCK_EX) != 0)
        if (errno != EINTR) throw Error(lock, std::strerror(errno));
    std::error_code ec;
    const auto stale = fs::file_time_type::clock::now() - std::chrono::hours(1);
    for (const auto& t : fs::directory_iterator(dir_ + "/tmp", ec))
        if (std::error_code e2; fs::last_write_time(t.path(), e2) < stale && !e2) fs::remove_all(t.path(), e2);
    if (max_bytes_ == 0) return 0;
    std::vector<Listed> all = list_entries(dir_);
    std::sort(all.begin(), all.end(), [](const Listed& a, const Listed& b) { return a.used < b.used; });
    std::uint64_t total = 0;
    for (const Listed& l : all) total += l.bytes;
    std::size_t removed = 0;
    for (const Listed& l : all) {
        if (total <= max_bytes_) break;
        if (l.key == keep) continue;
        remove_entry(l.path);
        total -= l.bytes, ++removed;
    }
    return removed;
}

}  // namespace parvo
