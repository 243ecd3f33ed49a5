// parvo_cli/streaming_options.h — --streaming auto|on|off, the one option every streaming tool shares.
//
//   parvo::Streaming mode = parvo::Streaming::auto_;
//   parvo::cli::add_streaming(app, mode);
//
// auto (default): streamed in bands when the in-memory working set would exceed --max-memory,
// else in memory; on: streamed, and an option that needs the whole image is a usage error
// naming it; off: in memory. The bytes written are the same; the option changes no output
// (changes_no_output: not in build or cache keys).
#pragma once
#include <parvo/streaming.h>

#include <CLI/CLI.hpp>

namespace parvo::cli {

CLI::Option* add_streaming(CLI::App& app, Streaming& mode);

}  // namespace parvo::cli
