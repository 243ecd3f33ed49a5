// Many files at once on the shared TBB arena, admitted by predicted peak memory (parvo/batch.h).
#include <parvo/batch.h>

#include <parvo/io.h>
#include <parvo/report.h>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <new>
#include <numeric>

namespace parvo {

namespace {

// One file: its key, the up-to-date check, the tool's job; every failure becomes the outcome.
void run_one(const BatchTool& t, const BatchOptions& o, FileOutcome& out) {
    Stopwatch sw;
    try {
        const std::string key = make_build_key(t.tool, t.options, {out.job.input}).digest();
        if (o.update && up_to_date(out.job.output, {out.job.input}, key)) {
            out.status = FileStatus::up_to_date;
        } else {
            // Isolated: a thread waiting inside this file's loops takes no other file's start.
            tbb::this_task_arena::isolate([&] { out.result = t.run(out.job, key); });
            out.status = FileStatus::built;
        }
    } catch (const UsageError& e) {
        out.status = FileStatus::failed, out.error = e.what(), out.remedy = e.remedy(), out.usage = true;
    } catch (const Error& e) {
        out.status = FileStatus::failed, out.error = e.what(), out.remedy = e.remedy();
    } catch (const std::bad_alloc&) {
        out.status = FileStatus::failed, out.error = out.job.input + ": out of memory", out.remedy = Remedy::memory_cap;
    } catch (const std::exception& e) {
        out.status = FileStatus::failed, out.error = out.job.input + ": " + e.what();
    }
    out.seconds = sw.seconds();
}

// Files start biggest first while what runs fits the budget; each one's end starts the next.
class Admission {
public:
    Admission(BatchResult& r, const BatchTool& t, const BatchOptions& o) : r_(r), t_(t), o_(o) {
        order_.resize(r.files.size());
        std::iota(order_.begin(), order_.end(), std::size_t(0));
        std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
            return r.files[a].predicted_bytes > r.files[b].predicted_bytes;
        });
    }
    void run() {
        {
            std::lock_guard<std::mutex> lock(m_);
            pump();
        }
        tg_.wait();
    }

private:
    void pump() {  // under m_
        for (auto it = order_.begin(); it != order_.end();) {
            const std::size_t need = r_.files[*it].predicted_bytes;
            if (running_ > 0 && used_ + need > r_.max_memory) {
                ++it;
                continue;
            }
            const std::size_t i = *it;
            it = order_.erase(it);
            used_ += need, ++running_;
            r_.peak_predicted = std::max(r_.peak_predicted, used_);
            tg_.run([this, i] { finish(i); });
        }
    }
    void finish(std::size_t i) {
        FileOutcome& f = r_.files[i];
        run_one(t_, o_, f);
        std::lock_guard<std::mutex> lock(m_);
        used_ -= f.predicted_bytes, --running_, ++done_;
        if (o_.on_done) o_.on_done(f, done_, r_.files.size());
        pump();
    }

    BatchResult& r_;
    const BatchTool& t_;
    const BatchOptions& o_;
    std::vector<std::size_t> order_;  // not yet started, biggest first
    std::mutex m_;
    tbb::task_group tg_;
    std::size_t used_ = 0, done_ = 0;
    int running_ = 0;
};

}  // namespace

BatchResult run_batch(const std::vector<FileJob>& jobs, const BatchTool& tool, const BatchOptions& o) {
    Stopwatch sw;
    BatchResult r;
    r.max_memory = o.max_memory ? o.max_memory : default_memory_cap();
    for (const FileJob& j : jobs) {
        FileOutcome f;
        f.job = j;
        try {
            f.predicted_bytes = tool.predict ? tool.predict(j) : 0;
        } catch (const Error&) {
            f.predicted_bytes = 0;  // unreadable: its own run reports why
        }
        r.files.push_back(std::move(f));
    }
    Admission(r, tool, o).run();
    for (const FileOutcome& f : r.files) {
        r.failed += f.status == FileStatus::failed;
        r.up_to_date += f.status == FileStatus::up_to_date;
    }
    r.seconds = sw.seconds();
    return r;
}

Json BatchResult::to_json() const {
    Json files_json = Json::array();
    for (const FileOutcome& f : files) {
        Json j = {{"input", f.job.input},
                  {"output", f.job.output},
                  {"status", to_string(f.status)},
                  {"seconds", f.seconds},
                  {"predicted_mib", double(f.predicted_bytes) / 1048576.0}};
        if (!f.job.set.empty()) j["udim"] = {{"set", f.job.set}, {"tile", f.job.udim}};
        if (f.status == FileStatus::failed) j["error"] = f.error;
        if (f.status == FileStatus::built) j["report"] = f.result.report;
        files_json.push_back(std::move(j));
    }
    return {{"files", files_json},
            {"total", files.size()},
            {"built", files.size() - failed - up_to_date},
            {"up_to_date", up_to_date},
            {"failed", failed},
            {"seconds", seconds},
            {"max_memory_mib", double(max_memory) / 1048576.0},
            {"peak_predicted_mib", double(peak_predicted) / 1048576.0},
            {"peak_mib", peak_memory_mib()}};
}

}  // namespace parvo
