// Output side of io: atomic temporary files, standard input/output, single-image writes.
#include <parvo/io.h>

#include "io_internal.h"
#include "oiio_plugin.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <map>
#include <mutex>
#include <optional>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace parvo {
namespace detail {

namespace {
std::string temp_dir() {
    const char* t = std::getenv("TMPDIR");
    return t && *t ? t : "/tmp";
}

// Copies until end of input; more than `limit` bytes is refused (an endless pipe must not fill
// the temporary folder), in the words `over` gives.
std::size_t copy_fd(int from, int to, const std::string& what, std::size_t limit, const std::string& over) {
    char buf[1 << 16];
    std::size_t total = 0;
    for (;;) {
        ssize_t n = ::read(from, buf, sizeof buf);
        if (n == 0) return total;
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(what, std::strerror(errno));
        }
        total += std::size_t(n);
        if (total > limit) throw Error(what, over, Remedy::memory_cap);
        for (ssize_t off = 0; off < n;) {
            ssize_t w = ::write(to, buf + off, size_t(n - off));
            if (w < 0) {
                if (errno == EINTR) continue;
                throw Error(what, std::strerror(errno));
            }
            off += w;
        }
    }
}

std::string over_cap(std::size_t cap) { return fmt::format("input is larger than the memory cap of {} MiB", cap >> 20); }

// One stream's copy: its descriptor (kept open until exit), size, and the error that ended it.
struct Spool {
    int fd = -1;
    std::size_t bytes = 0;
    std::size_t cap = 0;  // the limit it was copied under
    std::optional<Error> failed;
};

Spool copy_stream(const std::string& path, const std::string& shown, std::size_t max_bytes) {
    Spool s;
    const std::string dir = temp_dir();
    std::string over = over_cap(max_bytes);
    if (max_bytes == SIZE_MAX) {
        struct statvfs fs{};
        const double free = ::statvfs(dir.c_str(), &fs) == 0 ? double(fs.f_bavail) * double(fs.f_frsize) : 0;
        max_bytes = std::size_t(std::max(0.0, free - 67108864.0));
        over = fmt::format("input is larger than the {} MiB free in the temporary folder {} (TMPDIR chooses it)",
                           max_bytes >> 20, dir);
    }
    s.cap = max_bytes;
    int slot = -1;
    const std::string temp = make_temp_path(dir, "stdin", "", &slot);
    s.fd = ::open(temp.c_str(), O_RDWR | O_CLOEXEC);
    const int err = errno;
    remove_temp(temp, slot);  // unlinked at once: the descriptor keeps the bytes
    if (s.fd < 0) throw Error(shown, std::strerror(err));
    const int in = path == "-" ? 0 : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (in < 0) throw Error(shown, std::strerror(errno));
    try {
        s.bytes = copy_fd(in, s.fd, shown, max_bytes, over);
    } catch (const Error& e) {
        s.failed = e;
    }
    if (in != 0) ::close(in);
    return s;
}

std::mutex spool_mutex;
std::map<std::string, Spool> spools;  // by name: "-" or the pipe's path; the descriptors live until exit

}  // namespace

StdinFile::StdinFile(const std::string& path, std::size_t max_bytes) : path_(path), shown_(path) {
    struct stat st{};
    const bool pipe = path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
    if (path != "-" && !pipe) return;
    if (path == "-") shown_ = "<stdin>";
    std::lock_guard<std::mutex> lock(spool_mutex);
    auto it = spools.find(path);
    if (it == spools.end()) it = spools.emplace(path, copy_stream(path, shown_, max_bytes)).first;
    const Spool& s = it->second;
    if (s.failed) throw *s.failed;
    if (s.bytes > max_bytes) throw Error(shown_, over_cap(max_bytes), Remedy::memory_cap);
    path_ = "/proc/self/fd/" + std::to_string(s.fd);
}

namespace {
bool nearly_full(const std::string& file) {
    struct statvfs fs{};
    return ::statvfs(file.c_str(), &fs) == 0 && double(fs.f_bavail) * double(fs.f_frsize) < 1048576.0;
}
}  // namespace

void write_oiio(const std::string& file, const std::string& shown, const Image& img, const WriteOptions& opt) {
    const std::string no_space = std::strerror(ENOSPC);
    try {
        oiio(shown, fmt::format("writing this image as .{}", file_extension(shown))).write(file, shown, img, opt);
        // Writers without the checked proxy may have lost a short write silently: on a nearly
        // full file system, read the result back before trusting it.
        if (nearly_full(file)) {
            try {
                ReadOptions ro;
                ro.keep_storage = true;
                read_image(file, ro);
            } catch (const Error&) {
                throw Error(shown, no_space + " (the written file is incomplete)");
            }
        }
    } catch (const Error& e) {
        const std::string what = e.what();
        if (what.find(no_space) == std::string::npos && nearly_full(file))
            throw Error(shown, no_space + " (" + what.substr(std::min(what.size(), shown.size() + 2)) + ")");
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(shown, "out of memory while writing");
    } catch (const std::exception& e) {
        throw Error(shown, one_line(e.what(), file, shown));
    }
}

}  // namespace detail

AtomicOutput::AtomicOutput(std::string dest, std::string ext_for_stdout) : dest_(std::move(dest)) {
    if (dest_.empty()) throw UsageError("output path is empty");
    if (dest_ == "-") {
        temp_ = detail::make_temp_path(detail::temp_dir(), "stdout", ext_for_stdout, &slot_);
        return;
    }
    const auto slash = dest_.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : dest_.substr(0, slash));
    const std::string base = slash == std::string::npos ? dest_ : dest_.substr(slash + 1);
    if (base.empty()) throw Error(dest_, "names a folder, not a file");
    struct stat st{};
    if (::stat(dest_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw Error(dest_, "is a directory");
    try {
        temp_ = detail::make_temp_path(dir, base, file_extension(base), &slot_);
    } catch (const Error& e) {
        throw Error(dest_, std::string("cannot write beside it: ") + e.what());
    }
}

AtomicOutput::~AtomicOutput() {
    if (!done_ && !temp_.empty()) detail::remove_temp(temp_, slot_);
}

namespace {
// Outputs are fsynced only on request (PARVO_FSYNC=1): the rename already guarantees that a
// failed or killed run leaves no partial file; fsync adds durability across an OS crash or power
// loss, which maketx, oiiotool and compilers do not give either, and it cost 0.17-0.4 s per
// 268 MB output (a third of a 4096² box build).
bool wants_fsync() {
    const char* v = std::getenv("PARVO_FSYNC");
    return v && *v && std::string(v) != "0";
}

void flush_file(const std::string& path, const std::string& shown) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(shown, std::strerror(errno));
    if (::fsync(fd) != 0) {
        const int e = errno;
        ::close(fd);
        throw Error(shown, std::string("cannot flush to disk: ") + std::strerror(e));
    }
    ::close(fd);
}

// After the rename, make the new directory entry durable too. Best effort: some file systems
// cannot fsync a directory, and the destination is already complete either way.
void flush_directory(const std::string& dest) {
    const auto slash = dest.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : dest.substr(0, slash));
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}
}  // namespace

void AtomicOutput::commit() {
    if (done_) return;
    const std::string shown = dest_ == "-" ? "<stdout>" : dest_;
    if (dest_ == "-") {
        const int fd = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw Error(shown, std::strerror(errno));
        try {
            detail::copy_fd(fd, 1, shown, SIZE_MAX, "");
        } catch (...) {
            ::close(fd);
            throw;
        }
        ::close(fd);
        detail::remove_temp(temp_, slot_);
        done_ = true;
        return;
    }
    const bool durable = wants_fsync();
    if (durable) flush_file(temp_, shown);
    // An existing destination keeps its permission bits; a new one has the umask's (set at creation).
    struct stat st{};
    if (::stat(dest_.c_str(), &st) == 0 && ::chmod(temp_.c_str(), st.st_mode & 07777) != 0)
        throw Error(shown, std::string("cannot copy the permissions of the old file: ") + std::strerror(errno));
    if (::rename(temp_.c_str(), dest_.c_str()) != 0) throw Error(shown, std::strerror(errno));
    detail::forget_temp(slot_);
    done_ = true;
    if (durable) flush_directory(dest_);
}

void refuse_overwriting_input(const std::vector<std::string>& inputs, const std::string& out) {
    if (out == "-") return;
    struct stat so{};
    const bool out_exists = ::stat(out.c_str(), &so) == 0;
    for (const auto& in : inputs) {
        if (in == "-") continue;
        struct stat si{};
        if (in == out || (out_exists && ::stat(in.c_str(), &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino))
            throw UsageError(out + ": output would overwrite input " + in);
    }
}

}  // namespace parvo
