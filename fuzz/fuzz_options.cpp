// Fuzzes the option parsing every tool's front shares: enum names (parse_enum), wrap modes
// (parse_wrap), memory sizes (parse_memory_size), the finite_range validator and colour ramps
// (parse_ramp, bake-noise/bake-marble --ramp), --fixnan and --method. Each either
// accepts a value that round-trips and satisfies its contract, or throws UsageError.
#include <parvo/filter.h>
#include <parvo/image.h>
#include <parvo/io.h>
#include <parvo/pyramid.h>
#include <parvo/ramp.h>
#include <parvo/sample.h>
#include <parvo_cli/cli.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz_options: %s\n", what.c_str());
    std::abort();
}

template <class E>
void enum_round_trip(const std::string& s) {
    try {
        const E e = parvo::parse_enum<E>(s);
        if (std::string(parvo::to_string(e)) != s) fail("parse_enum accepted '" + s + "' but prints it differently");
    } catch (const parvo::UsageError& e) {
        if (std::string(e.what()).find("is not one of") == std::string::npos) fail("unhelpful enum error: " + std::string(e.what()));
    }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const std::string s(reinterpret_cast<const char*>(data) + 1, size - 1);
    switch (data[0] % 9) {
        case 0: enum_round_trip<parvo::Filter>(s); break;
        case 1: enum_round_trip<parvo::DataType>(s); break;
        case 2: enum_round_trip<parvo::ColorSpace>(s); break;
        case 3:
            try {
                const parvo::Wrap w = parvo::parse_wrap(s);
                const parvo::Wrap again = parvo::parse_wrap(parvo::to_string(w));
                if (again.s != w.s || again.t != w.t) fail("parse_wrap round trip changed '" + s + "'");
            } catch (const parvo::UsageError&) {
            }
            break;
        case 4:
            try {
                const std::size_t bytes = parvo::parse_memory_size(s);
                if (bytes < 1) fail("parse_memory_size('" + s + "') accepted zero");
            } catch (const parvo::UsageError&) {
            }
            break;
        case 5: {
            CLI::Validator v = parvo::cli::finite_range(-1e6, 1e6);
            std::string value = s;
            const std::string verdict = v(value);
            if (verdict.empty()) {
                std::size_t pos = 0;
                double d = 0;
                try {
                    d = std::stod(value, &pos);
                } catch (...) {
                    fail("finite_range accepted '" + s + "' which stod rejects");
                }
                if (!std::isfinite(d) || d < -1e6 || d > 1e6) fail("finite_range accepted out-of-range '" + s + "'");
            }
            break;
        }
        case 6:
            try {
                const parvo::ColorRamp r = parvo::parse_ramp(s);
                for (std::size_t i = 1; i < r.stops.size(); ++i)
                    if (!(r.stops[i].t > r.stops[i - 1].t)) fail("parse_ramp accepted unordered stops: '" + s + "'");
                float rgb[3];
                for (float v : {-1.f, 0.f, 0.3f, 1.f, 2.f}) {
                    r.eval(v, rgb);
                    for (float c : rgb)
                        if (!std::isfinite(c)) fail("ramp '" + s + "' gives a non-finite colour");
                }
            } catch (const parvo::UsageError&) {
            }
            break;
        case 7: enum_round_trip<parvo::FixNan>(s); break;
        case 8: enum_round_trip<parvo::Method>(s); break;
    }
    return 0;
}
