// parvo/asset_schedule.h — running a texbuild graph within a memory budget: Ninja pools, and
// a SLURM submit script. (layer: scene)
//
//   parvo::assign_pools(g, 8ull << 30);                       // jobs' `peak` must be set
//   parvo::write_text("build.ninja", g.ninja(...));           // `ninja -j N` stays within 8 GiB
//   parvo::write_text("submit.sh", parvo::slurm_script(g, {.logs = "/shared/logs"}));
//
// Pools (ninja has no weighted pools, so a budget becomes a few counted ones): jobs are grouped
// by memory class, the power of two at or above their predicted peak; a class's size is its
// largest peak. While the classes' sizes add up to more than the budget, the two largest
// classes merge (the larger size). Each class then gets one slot and a share of the rest of
// the budget in proportion to its work (jobs × size): depth = 1 + floor(rest × share / size),
// at most its job count. So the sizes of the jobs that can run at once add up to at most the
// budget, whatever ninja's -j: the guarantee holds unless one job alone is predicted over the
// budget (then its pool has depth 1 and it runs beside the others' slots; texbuild warns).
// A budget of 0 clears the pools.
//
// The SLURM script (bash) submits every job with `sbatch --parsable`, in graph order (each job
// after the jobs making its inputs): `--dependency=afterok:ID:...` and `--kill-on-invalid-dep=yes`
// (a failed job's dependents are cancelled, transitively), `--cpus-per-task` = `cpus` (the tool
// gets `-j cpus`), `--mem` = the predicted peak × `mem_margin` in MiB (none when unknown),
// `--job-name` parvo-TOOL-OUTPUT, `--output` LOGS/INDEX-TOOL-OUTPUT.log, `--wrap` the job's
// command (absolute paths: it runs from any folder or node that mounts them at the same
// place). It prints "ID TOOL OUTPUT" per job. If an sbatch fails, it cancels the jobs it has
// submitted and exits 1. `submit.sh --wait` then polls squeue until none of its jobs is
// pending or running, reads each one's state from scontrol (sacct when the controller has
// forgotten it), and prints "N jobs: C completed, F failed, X cancelled", one line per failed
// job with its log and per cancelled job with the failed or cancelled jobs it waited for;
// exit 1 if any job did not complete. Extra sbatch words (a partition, an account) go in
// `sbatch` or in the environment (SBATCH_PARTITION, ...).
#pragma once
#include <parvo/asset_graph.h>

#include <cstddef>
#include <string>
#include <vector>

namespace parvo {

// Sets g.pools and each job's pool for `budget` bytes (see above); returns the jobs predicted
// over the whole budget (indices).
std::vector<std::size_t> assign_pools(AssetGraph& g, std::size_t budget);
// The texbuild words that keep `budget` when the graph regenerates itself ("" for 0).
std::string budget_words(std::size_t budget);

struct SlurmOptions {
    std::string logs;                 // absolute folder of the jobs' logs
    int cpus = 1;                     // --cpus-per-task and the tools' -j
    double mem_margin = 1.25;         // --mem = peak × margin (the predictions' stated bound)
    std::vector<std::string> sbatch;  // more sbatch words for every job
};

std::string slurm_script(const AssetGraph& g, const SlurmOptions& o);

}  // namespace parvo
