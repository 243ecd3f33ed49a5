// --streaming (streaming_options.h).
#include <parvo_cli/cli.h>
#include <parvo_cli/streaming_options.h>

namespace parvo::cli {

CLI::Option* add_streaming(CLI::App& app, Streaming& mode) {
    return add_enum(app, "--streaming", mode,
                    "Stream the image in bands instead of holding it: auto when it would not fit --max-memory");
}

}  // namespace parvo::cli
