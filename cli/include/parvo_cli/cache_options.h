// parvo_cli/cache_options.h — --cache DIR and --cache-max SIZE: a job's outputs from the shared cache.
//
//   setup:  parvo::cli::add_cache(app, c);
//   body:   return parvo::cli::cached(c, {inputs, outputs}, [&] { ...build outputs...; return 0; });
//
// The key (make_build_key, XXH3-128) covers the tool, parvo's version, the checksum of the
// tool's executable, every option given but those that change no output bit
// (changes_no_output: -o, -j, -q, -v, --report, --max-memory, --streaming, -u, --compare, --cache,
// --cache-max; parvo-maketx's -o, -u, -v, --runstats), each option or positional value that
// names a file replaced by the checksum of its bytes (so the same input under another path
// hits), the declared inputs' bytes (UDIM tiles), the outputs' extensions and the file $OCIO
// names. A hit serves the entry onto the
// outputs (parvo/cache.h) and skips `build`; a miss runs `build` and, when it returns 0,
// inserts the outputs and evicts down to --cache-max (a cache that cannot take them is a
// warning). Standard input or output ("-"), a declared input that is not a file (the build
// reports it as without a cache) and outputs not known before the build (none declared:
// mkmip --layout levels) bypass the cache. An output that is also an input is
// refused (UsageError) before a hit, as the build would. The report (--report) gains
// "cache": {"status", "key", "dir"}; a hit's report has only that, tool, version and "outputs".
#pragma once
#include <parvo_cli/cli.h>

#include <functional>
#include <string>
#include <vector>

namespace parvo::cli {

struct CacheFiles {
    std::vector<std::string> inputs;   // files the job reads that no option names (UDIM tiles)
    std::vector<std::string> outputs;  // every file the job writes, in a fixed order
};

// --cache DIR and --cache-max SIZE, into c.cache and c.cache_max.
void add_cache(CLI::App& app, Common& c);

// The cache key of this command line with `f`'s files (32 hex digits).
std::string cache_key(const CLI::App& app, const CacheFiles& f);

// `build`, unless --cache holds the outputs (see above).
int cached(const Common& c, const CacheFiles& f, const std::function<int()>& build);

// What cached() adds to the report of the job it runs (null: no --cache).
const Json& cache_report();

}  // namespace parvo::cli
