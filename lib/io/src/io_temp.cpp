// Temporary files: unique names under parallel runs, and removal when the process is interrupted.
//
// Every temporary file is created with O_EXCL under a random name, so any number of processes
// writing into one folder never share one. Each is registered in a fixed table that the
// SIGINT/SIGTERM/SIGHUP/SIGQUIT/SIGPIPE handler walks to unlink them before the process dies with
// the same signal. kill -9 cannot be caught: that is why a temporary is never the destination.
#include "io_internal.h"

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace parvo::detail {

namespace {

// Plain arrays, no allocation: the signal handler may only read them and call unlink().
constexpr int num_slots = 64;
constexpr std::size_t max_path = 4096;
struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being written, 2 holds a path to remove
    char path[max_path];
};
Slot slots[num_slots];

extern "C" void remove_temps_and_die(int sig) {
    for (auto& s : slots)
        if (s.state.load() == 2) ::unlink(s.path);
    // SA_RESETHAND restored the default action; re-raising ends the process as the signal would.
    ::raise(sig);
}

void install_handlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) {
            struct sigaction old{};
            if (::sigaction(sig, nullptr, &old) != 0) continue;
            // Leave the application's own handlers and ignored signals alone.
            if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
            struct sigaction sa{};
            sa.sa_handler = remove_temps_and_die;
            sigemptyset(&sa.sa_mask);
            sa.sa_flags = SA_RESETHAND;
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

int register_path(const std::string& path) {
    if (path.size() >= max_path) return -1;
    install_handlers();
    for (int i = 0; i < num_slots; ++i) {
        int expected = 0;
        if (slots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
            slots[i].state.store(2);
            return i;
        }
    }
    return -1;  // more than 64 at once: those few are not cleaned up on a signal
}

std::string random_tag() {
    unsigned char b[8];
    if (::getrandom(b, sizeof b, 0) != ssize_t(sizeof b)) {
        static std::atomic<unsigned> counter{0};
        const unsigned long v = (unsigned long)::getpid() * 1000003ul + counter++;
        std::memcpy(b, &v, sizeof b);
    }
    static const char digits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    std::string s;
    for (unsigned char c : b) s += digits[c % 36];
    return s;
}

}  // namespace

std::string make_temp_path(const std::string& dir, const std::string& base, const std::string& ext, int* slot) {
    // Keep the name within NAME_MAX whatever the destination's length.
    const std::string stem = base.size() > 120 ? base.substr(0, 120) : base;
    for (int attempt = 0; attempt < 100; ++attempt) {
        const std::string path = dir + "/." + stem + ".parvo-tmp-" + random_tag() + (ext.empty() ? "" : "." + ext);
        // 0666 under the umask, like any new file; O_EXCL makes the name ours alone.
        const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno == EEXIST) continue;
        if (fd < 0) throw Error(dir, std::string("cannot create a temporary file here: ") + std::strerror(errno));
        ::close(fd);
        *slot = register_path(path);
        return path;
    }
    throw Error(dir, "cannot find an unused temporary file name");
}

void forget_temp(int slot) {
    if (slot >= 0 && slot < num_slots) slots[slot].state.store(0);
}

void remove_temp(const std::string& path, int slot) {
    ::unlink(path.c_str());  // before forgetting: a signal in between must still find it
    forget_temp(slot);
}

}  // namespace parvo::detail
