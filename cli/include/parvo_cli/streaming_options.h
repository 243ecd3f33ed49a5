// parvo_cli/streaming_options.h — --streaming auto|on|off, one meaning in every tool that has it.
//
//   setup:  parvo::cli::add_streaming(app, o.streaming);      // a parvo::Streaming (parvo/stream.h)
//   body:   the job picks its path: parvo::streams(o.streaming, in_memory_bytes, cap)
//
// auto (the default) keeps the in-memory path unless its working set would exceed --max-memory;
// on streams always (an option the streamed path lacks is a usage error naming it); off never
// streams (and --max-memory then refuses what does not fit). The output bytes are the same.
// --streaming changes no output bit: the build cache's key leaves it out (batch_options.cpp).
#pragma once
#include <parvo/stream.h>

#include <CLI/CLI.hpp>

namespace parvo::cli {

CLI::Option* add_streaming(CLI::App& app, Streaming& mode);

}  // namespace parvo::cli
