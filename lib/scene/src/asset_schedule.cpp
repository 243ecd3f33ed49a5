// A texbuild graph within a memory budget: Ninja pools and the SLURM submit script (asset_schedule.h).
#include <parvo/asset_schedule.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace parvo {

namespace {

namespace fs = std::filesystem;

struct MemoryClass {
    double size = 0, work = 0;  // largest peak; jobs × size
    std::vector<std::size_t> jobs;
};

}  // namespace

std::vector<std::size_t> assign_pools(AssetGraph& g, std::size_t budget) {
    g.pools.clear();
    for (AssetJob& j : g.jobs) j.pool.clear();
    std::vector<std::size_t> over;
    if (budget == 0) return over;
    std::map<int, MemoryClass> by_exponent;  // ascending
    for (std::size_t i = 0; i < g.jobs.size(); ++i) {
        const double peak = double(std::max<std::size_t>(g.jobs[i].peak, 1));
        if (peak > double(budget)) over.push_back(i);
        MemoryClass& c = by_exponent[int(std::ceil(std::log2(peak)))];
        c.size = std::max(c.size, peak), c.jobs.push_back(i);
    }
    std::vector<MemoryClass> classes;  // largest first
    for (auto it = by_exponent.rbegin(); it != by_exponent.rend(); ++it) classes.push_back(it->second);
    auto total = [&] {
        double t = 0;
        for (const MemoryClass& c : classes) t += c.size;
        return t;
    };
    while (classes.size() > 1 && total() > double(budget)) {
        classes[0].jobs.insert(classes[0].jobs.end(), classes[1].jobs.begin(), classes[1].jobs.end());
        classes.erase(classes.begin() + 1);
    }
    double work = 0;
    for (MemoryClass& c : classes) work += c.work = c.size * double(c.jobs.size());
    const double rest = std::max(0.0, double(budget) - total());
    for (const MemoryClass& c : classes) {
        const double extra = std::floor(rest * (c.work / work) / c.size);
        const int depth = int(std::min(double(c.jobs.size()), 1 + extra));
        const std::string name = fmt::format("mem{}m", std::size_t(std::ceil(c.size / 1048576)));
        g.pools.emplace_back(name, depth);
        for (std::size_t i : c.jobs) g.jobs[i].pool = name;
    }
    return over;
}

std::string budget_words(std::size_t budget) { return budget ? " --max-memory " + std::to_string(budget) : ""; }

namespace {

// The script's fixed parts; job lines go between them.
constexpr const char* kHead = R"SH(set -euo pipefail
case "${1-}" in
  --wait) wait=1 ;;
  "") wait=0 ;;
  *) echo "usage: $0 [--wait]" >&2; exit 2 ;;
esac
ids=() names=() logs=() after=()
cancel_submitted() {
  echo "$0: error: sbatch failed for ${names[${#ids[@]}]}; cancelling the ${#ids[@]} jobs submitted" >&2
  [ ${#ids[@]} -eq 0 ] || scancel "${ids[@]}" || true
  exit 1
}
# job INDEX NAME LOG CPUS MEM AFTER COMMAND [SBATCH WORDS]
job() {
  local i=$1 d dep=() mem=() id
  names[$i]=$2 logs[$i]=$3 after[$i]=$6
  for d in $6; do dep+=("${ids[$d]}"); done
  [ ${#dep[@]} -eq 0 ] || dep=("--dependency=afterok:$(IFS=:; echo "${dep[*]}")")
  [ "$5" = 0 ] || mem=("--mem=$5M")
  id=$(sbatch --parsable --job-name="$2" --output="$3" --cpus-per-task="$4" "${mem[@]}" --kill-on-invalid-dep=yes \
    "${dep[@]}" "${@:8}" --wrap="$7") || cancel_submitted
  ids[$i]=${id%%;*}
  echo "${ids[$i]} $2"
}
)SH";

constexpr const char* kWait = R"SH([ "$wait" = 1 ] || exit 0
[ ${#ids[@]} -gt 0 ] || { echo "0 jobs: 0 completed, 0 failed, 0 cancelled"; exit 0; }
all=$(IFS=,; echo "${ids[*]}")
while :; do
  left=$(squeue -h -j "$all" -t PENDING,CONFIGURING,RUNNING,COMPLETING,SUSPENDED -o %i) ||
    { echo "$0: error: squeue failed" >&2; exit 1; }
  [ -n "$left" ] || break
  sleep 1
done
state_of() {
  local s
  s=$(scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2) || true
  [ -n "$s" ] || s=$(sacct -n -X -P -j "$1" -o State 2>/dev/null | head -n 1 | cut -d' ' -f1) || true
  echo "${s:-UNKNOWN}"
}
states=() completed=0 failed=0 cancelled=0
for i in "${!ids[@]}"; do
  states[$i]=$(state_of "${ids[$i]}")
  case ${states[$i]} in
    COMPLETED) completed=$((completed + 1)) ;;
    CANCELLED) cancelled=$((cancelled + 1)) ;;
    *) failed=$((failed + 1)) ;;
  esac
done
echo "${#ids[@]} jobs: $completed completed, $failed failed, $cancelled cancelled"
for i in "${!ids[@]}"; do
  case ${states[$i]} in
    COMPLETED) ;;
    CANCELLED)
      why=""
      for d in ${after[$i]}; do [ "${states[$d]}" = COMPLETED ] || why+=" ${names[$d]} (${states[$d]})"; done
      echo "cancelled: ${names[$i]} (job ${ids[$i]}), waiting for:${why:- -}" ;;
    *) echo "failed: ${names[$i]} (job ${ids[$i]}, ${states[$i]}): see ${logs[$i]}" ;;
  esac
done
[ $((failed + cancelled)) -eq 0 ]
)SH";

// "parvo-mkmip-rock01_albedo.tx": the job's name in squeue and in its log's name.
std::string job_name(const AssetJob& j) {
    return "parvo-" + j.tool + "-" + fs::path(j.outputs.at(0)).filename().string();
}

}  // namespace

std::string slurm_script(const AssetGraph& g, const SlurmOptions& o) {
    std::string s = "#!/usr/bin/env bash\n";
    s += "# Written by texbuild from " + g.scene_file + ": submits the build's " + std::to_string(g.jobs.size()) +
         " jobs to SLURM and prints their ids;\n# `" + "submit.sh --wait` also waits for them and lists the failed "
         "jobs and the ones cancelled after them (exit 1 if any).\n";
    s += kHead;
    std::string extra;
    for (const std::string& w : o.sbatch) extra.append(" ").append(shell_quote(w));
    std::set<std::string> dirs = {o.logs};  // the outputs' folders too: the tools make none
    for (const AssetJob& j : g.jobs)
        for (const std::string& out : j.outputs) dirs.insert(fs::path(out).parent_path().string());
    s += "mkdir -p";
    for (const std::string& d : dirs) s.append(" ").append(shell_quote(d));
    s += "\n";
    const std::vector<std::vector<std::size_t>> after = g.waits();
    for (std::size_t i = 0; i < g.jobs.size(); ++i) {
        const AssetJob& j = g.jobs[i];
        std::string deps;
        for (std::size_t d : after[i]) deps.append(deps.empty() ? "" : " ").append(std::to_string(d));
        const std::size_t mib = j.peak ? std::size_t(std::ceil(double(j.peak) * o.mem_margin / 1048576)) : 0;
        const std::string log = (fs::path(o.logs) / fmt::format("{}-{}.log", i, job_name(j))).string();
        s += fmt::format("job {} {} {} {} {} {} {}{}\n", i, shell_quote(job_name(j)), shell_quote(log), o.cpus, mib,
                         shell_quote(deps), shell_quote(g.command_line(j) + " -j " + std::to_string(o.cpus)), extra);
    }
    return s + kWait;
}

}  // namespace parvo
