// texrender — renders the seed scenes with a texture and compares the sampling methods.
#include "options.h"

#include <parvo_cli/cache_options.h>

int main(int argc, char** argv) {
    texrender::Front f;
    parvo::TexrenderOptions& o = f.o;
    return parvo::cli::run(
        "texrender", "render the seed scenes with a texture; compare sampling methods against a reference", argc, argv,
        [&](CLI::App& app, parvo::cli::Common& c) { texrender::add_options(app, c, f); },
        [&](const parvo::cli::Common& c) {
            if (f.write_bricks) return parvo::write_bricks(o.output, o.brick_size), 0;
            if (c.max_memory) o.max_memory = *c.max_memory;
            o.measure = !c.report.empty();
            // Cached: the render alone. Tables and plots hold measured times, a scene file reads
            // textures no option names: those runs bypass the cache (no outputs declared).
            const bool image_only = o.scene_file.empty() && o.markdown.empty() && o.csv.empty() && o.plot.empty() &&
                                    o.each.empty() && o.save_reference.empty();
            parvo::cli::CacheFiles files;
            if (image_only) files.outputs = {o.output};
            return parvo::cli::cached(c, files, [&] {
                parvo::cli::Progress progress(c, "rendering");
                o.progress = [&](double x) { progress(x); };
                parvo::cli::finish(c, parvo::run_texrender(o));
                return 0;
            });
        });
}
