// The strip engine of the order-1 builder (sat_build.cpp only; the method is described there).
#pragma once
#include "sat_internal.h"
#include "sat_kernels.h"

#include <tbb/cache_aligned_allocator.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <mutex>

namespace parvo::detail {

// Row buffers from oneTBB's allocator, which keeps freed blocks for the next build: malloc would
// map and unmap them each time (page faults, and TLB shootdowns on the other threads).
template <class T> using Row = std::vector<T, tbb::cache_aligned_allocator<T>>;

// One table's strips for kernel K. K provides: In (input element), A (accumulator), Word
// (stored), row(y, scratch) -> const In*, and the static kernels in sat_kernels.h.
template <class K> struct Strips {
    using A = typename K::A;
    using Word = typename K::Word;
    using In = typename K::In;
    struct Token {  // a strip in flight: its row buffers, max |T| and sums |v - offset|
        int strip = 0;
        Row<A> buf;
        Row<In> scratch;
        std::vector<double> mx, abs;
    };
    SatData& d;
    const K& k;
    const int w, h, c;
    const std::size_t n;
    int sh, strips, ntokens, lanes;  // strip height, count, tokens, lanes of the abs sums
    ProgressSink progress;
    std::vector<Token> pool;
    std::vector<Token*> free_list;
    std::mutex pool_mutex;
    std::vector<double> strip_abs;
    Row<A> above;  // column totals of every strip so far
    int next = 0;

    // Strips of about 4 MiB of input: each strip costs a few passes over n-wide rows, and the
    // second read comes from L3 anyway (measured: 4096² 4-channel float builds ~15% faster than
    // with 768 KiB strips that would fit L2).
    static int strip_height(std::size_t n, int h) {
        const std::size_t in_row_bytes = std::max<std::size_t>(1, n * sizeof(In));
        const int sh = int(std::clamp<std::size_t>((std::size_t(4) << 20) / in_row_bytes, 1, 1024));
        return std::max(1, std::min(sh, (h + 7) / 8));
    }
    Strips(SatData& d, const K& k, const std::function<void(double)>& progress_fn)
        : d(d), k(k), w(d.w), h(d.h), c(d.c), n(std::size_t(d.w) * d.c), sh(strip_height(n, h)),
          strips((h + sh - 1) / sh), ntokens(std::max(2, 2 * tbb::this_task_arena::max_concurrency() + 1)),
          lanes(std::max(c, 16)),  // the kernels' lanes of sum |v - offset| (see sat_kernels.h)
          progress(progress_fn, strips), pool(static_cast<std::size_t>(ntokens)),
          strip_abs(std::size_t(strips) * lanes, 0.0), above(n, A(0)) {
        d.strips = strips;
        for (auto& t : pool) {
            t.buf.resize(n);
            t.scratch.resize(K::needs_scratch ? n : 0);
            t.mx.assign(std::size_t(c), 0.0);
            t.abs.assign(std::size_t(std::max(c, 16)), 0.0);
            free_list.push_back(&t);
        }
    }
    Token* take(tbb::flow_control& fc) {  // the next strip's token, serial in order
        if (next >= strips) {
            fc.stop();
            return nullptr;
        }
        std::lock_guard<std::mutex> lock(pool_mutex);
        Token* t = free_list.back();
        free_list.pop_back();
        t->strip = next++;
        return t;
    }
    void totals(Token& t) const {  // the strip's column totals, in parallel
        std::fill(t.buf.begin(), t.buf.end(), A(0));
        if (t.strip + 1 < strips) {  // the last strip's totals feed nobody
            const int y0 = t.strip * sh, y1 = std::min(h, y0 + sh);
            if (!k.strip_totals(y0, y1, t.buf.data()))
                for (int y = y0; y < y1; ++y) k.totals(k.row(y, t.scratch.data()), t.buf.data(), w, c);
        }
    }
    void carry(Token& t) {  // serial, in strip order: buf becomes the column sums above the strip
        for (std::size_t i = 0; i < n; ++i) {
            const A mine = t.buf[i];
            t.buf[i] = above[i];
            above[i] += mine;
        }
    }
    void rows(Token& t) {  // the strip's table rows, in parallel
        // buf holds the column sums above the strip; their row prefix starts the strip.
        kernels::row_prefix_inplace(t.buf.data(), w, c);
        const int y0 = t.strip * sh, y1 = std::min(h, y0 + sh);
        A* buf = t.buf.data();
        const A* prev = buf;
        for (int y = y0; y < y1; ++y) {
            Word* row = d.row<Word>(y + 1);
            for (int ch = 0; ch < c; ++ch) row[ch] = Word(0);
            Word* entries = row + c;
            const In* in = k.row(y, t.scratch.data());
            if constexpr (std::is_same_v<A, Word>) {
                if (k.stream) {  // column sums stay in buf, the table row is streamed
                    k.rows(in, buf, buf, entries, w, c, t.mx.data(), t.abs.data());
                } else {  // the table row above is the column sums
                    k.rows(in, prev, entries, static_cast<Word*>(nullptr), w, c, t.mx.data(), t.abs.data());
                    prev = entries;
                }
            } else {  // float32 words: the column sums stay in double in buf
                k.rows(in, buf, buf, entries, w, c, t.mx.data(), t.abs.data());
            }
        }
        // Sums |v - offset| per strip, reduced in strip order below: the same bits
        // whatever the threads did.
        std::copy(t.abs.begin(), t.abs.end(), strip_abs.begin() + std::ptrdiff_t(t.strip) * lanes);
        std::fill(t.abs.begin(), t.abs.end(), 0.0);
        progress.step();
        std::lock_guard<std::mutex> lock(pool_mutex);
        free_list.push_back(&t);
    }
    void finish() {  // per-channel bounds; the table's top row is zero
        d.max_abs.assign(std::size_t(c), 0.0);
        d.abs_sum.assign(std::size_t(c), 0.0);
        for (const auto& t : pool)
            for (int ch = 0; ch < c; ++ch) d.max_abs[ch] = std::max(d.max_abs[ch], t.mx[ch]);
        for (std::size_t i = 0; i < strip_abs.size(); ++i) d.abs_sum[(i % lanes) % c] += strip_abs[i];
        Word* top = d.row<Word>(0);
        std::fill(top, top + d.row_words(), Word(0));
    }
};

// Runs the strip pipeline for one kernel.
template <class K> void run_strips(SatData& d, const K& k, const std::function<void(double)>& progress_fn) {
    Strips<K> s(d, k, progress_fn);
    using Token = typename Strips<K>::Token;
    tbb::parallel_pipeline(
        std::size_t(s.ntokens),
        tbb::make_filter<void, Token*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) { return s.take(fc); }) &
            tbb::make_filter<Token*, Token*>(tbb::filter_mode::parallel, [&](Token* t) { s.totals(*t); return t; }) &
            tbb::make_filter<Token*, Token*>(tbb::filter_mode::serial_in_order, [&](Token* t) { s.carry(*t); return t; }) &
            tbb::make_filter<Token*, void>(tbb::filter_mode::parallel, [&](Token* t) { s.rows(*t); }));
    s.finish();
}

}  // namespace parvo::detail
