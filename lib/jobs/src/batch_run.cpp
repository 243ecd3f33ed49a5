// Many files at once on the shared TBB arena, admitted by predicted peak memory (parvo/batch.h).
#include <parvo/batch.h>

#include <parvo/io.h>
#include <parvo/report.h>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <exception>
#include <map>
#include <mutex>
#include <new>
#include <numeric>

namespace parvo {

namespace {

void record_failure(FileOutcome& out, const std::exception_ptr& e) {
    out.status = FileStatus::failed;
    try {
        std::rethrow_exception(e);
    } catch (const UsageError& u) {
        out.error = u.what(), out.remedy = u.remedy(), out.usage = true;
    } catch (const Error& x) {
        out.error = x.what(), out.remedy = x.remedy();
    } catch (const std::bad_alloc&) {
        out.error = out.job.input + ": out of memory", out.remedy = Remedy::memory_cap;
    } catch (const std::exception& x) {
        out.error = out.job.input + ": " + x.what();
    }
}

// One unit (a file, or a UDIM set run together): keys, the up-to-date check, the tool's job;
// every failure becomes the outcome of each of its files.
void run_unit(const BatchTool& t, const BatchOptions& o, std::vector<FileOutcome*>& files) {
    Stopwatch sw;
    try {
        std::vector<std::string> all, keys;
        for (const FileOutcome* f : files) all.push_back(f->job.input);
        bool fresh = o.update;
        for (std::size_t i = 0; i < files.size(); ++i) {
            std::vector<std::string> inputs = all;  // its own bytes first, then the set's others
            std::rotate(inputs.begin(), inputs.begin() + std::ptrdiff_t(i), inputs.begin() + std::ptrdiff_t(i) + 1);
            keys.push_back(make_build_key(t.tool, t.options, inputs).digest());
            fresh = fresh && up_to_date(files[i]->job.output, inputs, keys.back());
        }
        std::vector<JobResult> results(files.size());
        // Isolated: a thread waiting inside this unit's loops takes no other unit's start.
        if (!fresh)
            tbb::this_task_arena::isolate([&] {
                if (files.size() == 1) return void(results[0] = t.run(files[0]->job, keys[0]));
                std::vector<FileJob> jobs;
                for (const FileOutcome* f : files) jobs.push_back(f->job);
                results = t.run_set(jobs, keys);
            });
        for (std::size_t i = 0; i < files.size(); ++i) {
            files[i]->status = fresh ? FileStatus::up_to_date : FileStatus::built;
            if (!fresh) files[i]->result = std::move(results[i]);
        }
    } catch (...) {
        for (FileOutcome* f : files) record_failure(*f, std::current_exception());
    }
    for (FileOutcome* f : files) f->seconds = sw.seconds();
}

// Files start biggest first while what runs fits the budget; each one's end starts the next.
class Admission {
public:
    Admission(BatchResult& r, const BatchTool& t, const BatchOptions& o) : r_(r), t_(t), o_(o) {
        std::map<std::string, std::size_t> sets;  // with run_set: a UDIM set's unit
        for (std::size_t i = 0; i < r.files.size(); ++i) {
            const std::string& set = r.files[i].job.set;
            if (t.run_set && !set.empty()) {
                auto [it, fresh] = sets.emplace(set, units_.size());
                if (!fresh) {
                    units_[it->second].files.push_back(i);
                    units_[it->second].bytes += r.files[i].predicted_bytes;
                    continue;
                }
            }
            units_.push_back({{i}, r.files[i].predicted_bytes});
        }
        order_.resize(units_.size());
        std::iota(order_.begin(), order_.end(), std::size_t(0));
        std::stable_sort(order_.begin(), order_.end(),
                         [&](std::size_t a, std::size_t b) { return units_[a].bytes > units_[b].bytes; });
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
            const std::size_t need = units_[*it].bytes;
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
    void finish(std::size_t u) {
        std::vector<FileOutcome*> files;
        for (std::size_t i : units_[u].files) files.push_back(&r_.files[i]);
        run_unit(t_, o_, files);
        std::lock_guard<std::mutex> lock(m_);
        used_ -= units_[u].bytes, --running_;
        for (const FileOutcome* f : files) {
            ++done_;
            if (o_.on_done) o_.on_done(*f, done_, r_.files.size());
        }
        pump();
    }

    struct Unit {
        std::vector<std::size_t> files;
        std::size_t bytes = 0;
    };
    std::vector<Unit> units_;

    BatchResult& r_;
    const BatchTool& t_;
    const BatchOptions& o_;
    std::vector<std::size_t> order_;  // units not yet started, biggest first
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
