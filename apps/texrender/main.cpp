// texrender — renders the seed scenes with a texture and compares the sampling methods.
#include "options.h"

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
            parvo::cli::Progress progress(c, "rendering");
            o.progress = [&](double x) { progress(x); };
            parvo::cli::finish(c, parvo::run_texrender(o));
            return 0;
        });
}
