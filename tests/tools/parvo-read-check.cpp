// parvo-read-check — a test helper (never installed) that exercises the library's I/O path the
// way a tool does, so the reliability tests mean something before every tool exists.
//
//   parvo-read-check FILE [-o OUT]            read_image (and write_image to OUT when given)
//   parvo-read-check --probe FILE             probe_image only
//   parvo-read-check --generate 4096x4096x4 -o OUT.exr   write a synthetic image (slow enough
//                                             to be killed mid-write by the atomic-output test)
//   parvo-read-check --each FILE...           read each in this one process; print one line per
//                                             file on stdout: "ok FILE nonfinite=N" or the error
//   parvo-read-check --stream --each FILE...  the same through RowReader (parvo/stream.h)
// Exit status and messages are the tools' own (parvo::cli::run).
#include <parvo/repair.h>
#include <parvo/io.h>
#include <parvo/stream.h>
#include <parvo_cli/cli.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

// Every row of `path` through RowReader, 7 rows a read (crossing its bands anywhere).
parvo::Image read_streamed(const std::string& path) {
    auto r = parvo::RowReader::open(path);
    parvo::Image img(r->spec(), r->storage(), parvo::Uninitialized{});
    while (r->next_row() < img.height()) {
        const int n = std::min(7, img.height() - r->next_row());
        r->read(n, img.row<unsigned char>(r->next_row()));
    }
    return img;
}

}  // namespace

int main(int argc, char** argv) {
    std::string input, output, generate, max_memory, type = "half", compression;
    std::vector<std::string> each;
    bool probe = false, stream = false;
    return parvo::cli::run(
        "parvo-read-check", "read (and optionally rewrite) one image through parvo's I/O", argc, argv,
        [&](CLI::App& app, parvo::cli::Common&) {
            app.add_option("input", input, "Image to read ('-' = standard input)");
            app.add_option("-o,--output", output, "Write what was read (or generated) here");
            app.add_flag("--probe", probe, "Only read the header (probe_image)");
            app.add_option("--generate", generate, "Write a synthetic WxHxC image instead of reading");
            app.add_option("--max-memory", max_memory, "Memory cap, e.g. 512M");
            app.add_option("--type", type, "Data type for --generate");
            app.add_option("--compression", compression, "Output compression");
            app.add_option("--each", each, "Read every one of these files, reporting each");
            app.add_flag("--stream", stream, "With --each: read through RowReader (parvo/stream.h), a few rows at a time");
        },
        [&](const parvo::cli::Common&) {
            parvo::WriteOptions wo;
            wo.compression = compression;
            if (!generate.empty()) {
                int w = 0, h = 0, c = 0;
                if (std::sscanf(generate.c_str(), "%dx%dx%d", &w, &h, &c) != 3 || w <= 0 || h <= 0 || c <= 0)
                    throw parvo::UsageError("--generate wants WxHxC, e.g. 2048x2048x4");
                if (output.empty()) throw parvo::UsageError("--generate needs -o");
                parvo::Image img(w, h, c, parvo::parse_enum<parvo::DataType>(type));
                // Deterministic noise: compresses badly, so writes take time and fill disks.
                std::vector<float> row(std::size_t(w) * c);
                uint32_t state = 2463534242u;
                for (int y = 0; y < h; ++y) {
                    for (auto& v : row) {
                        state ^= state << 13, state ^= state >> 17, state ^= state << 5;
                        v = float(state >> 8) / 16777216.f;
                    }
                    img.set_row(y, row.data());
                }
                parvo::write_image(output, img, wo);
                return 0;
            }
            if (!each.empty()) {
                for (const auto& f : each) try {
                        const parvo::Image img = stream ? read_streamed(f) : parvo::read_image(f);
                        fmt::print("ok {} nonfinite={}\n", f, parvo::find_nonfinite(img).count);
                    } catch (const parvo::Error& e) {
                        fmt::print("{}\n", e.what());
                    }
                return 0;
            }
            if (input.empty()) throw parvo::UsageError("an input file is required");
            parvo::ReadOptions ro;
            if (!max_memory.empty()) ro.max_memory = parvo::parse_memory_size(max_memory);
            if (!output.empty()) parvo::refuse_overwriting_input({input}, output);
            if (probe) {
                const parvo::ImageInfo info = parvo::probe_image(input, ro);
                fmt::print("{} {}x{}x{} {}\n", info.format, info.spec.width, info.spec.height, info.spec.channels,
                           parvo::to_string(info.spec.original_type));
                return 0;
            }
            const parvo::Image img = parvo::read_image(input, ro);
            if (!output.empty()) parvo::write_image(output, img, wo);
            return 0;
        });
}
