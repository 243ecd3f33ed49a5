#include <parvo_cli/streaming_options.h>

namespace parvo::cli {

CLI::Option* add_streaming(CLI::App& app, Streaming& mode) {
    auto* opt = app.add_option_function<std::string>(
        "--streaming", [&mode](const std::string& s) { mode = parse_enum<Streaming>(s); },
        "Stream the image in bands: auto (when the in-memory working set exceeds --max-memory), on, off (default: auto)");
    opt->type_name("MODE");
    return opt;
}

}  // namespace parvo::cli
