// Inputs, UDIM patterns and output templates to (input, output) jobs (parvo/batch.h).
#include <parvo/batch.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

namespace parvo {

namespace fs = std::filesystem;

namespace {

enum class Token { udim, uvtile, udim_printf };

struct TokenSpelling {
    Token token;
    const char* text;
};
constexpr TokenSpelling kTokens[] = {{Token::udim, "<UDIM>"}, {Token::uvtile, "<UVTILE>"}, {Token::udim_printf, "%(UDIM)d"}};

struct Found {
    Token token;
    std::size_t at = 0, size = 0;
};

// The first UDIM token in `s`, if any.
std::optional<Found> find_token(const std::string& s) {
    std::optional<Found> best;
    for (const TokenSpelling& t : kTokens) {
        const std::size_t at = s.find(t.text);
        if (at != std::string::npos && (!best || at < best->at)) best = Found{t.token, at, std::string(t.text).size()};
    }
    return best;
}

std::string tile_text(Token t, int udim) {
    const int u = (udim - 1001) % 10, v = (udim - 1001) / 10;
    return t == Token::uvtile ? fmt::format("u{}_v{}", u + 1, v + 1) : std::to_string(udim);
}

// The tile a token's text names (0 if it names none): "1001".."1999"+, or "uU_vV" with U in 1..10.
int parse_tile(Token t, const std::string& s) {
    auto number = [](const std::string& d) -> long {
        if (d.empty() || d.size() > 6 || d[0] == '0' || !std::all_of(d.begin(), d.end(), ::isdigit)) return -1;
        return std::stol(d);
    };
    if (t != Token::uvtile) {
        const long n = number(s);
        return n >= 1001 && (n - 1001) % 10 < 10 ? int(n) : 0;
    }
    const std::size_t us = s.find("_v");
    if (s.size() < 4 || s[0] != 'u' || us == std::string::npos) return 0;
    const long u = number(s.substr(1, us - 1)), v = number(s.substr(us + 2));
    return u >= 1 && u <= 10 && v >= 1 && v <= 100000 ? int(1001 + (u - 1) + 10 * (v - 1)) : 0;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

bool has_name_field(const std::string& t) {
    return t.find("{stem}") != std::string::npos || t.find("{name}") != std::string::npos;
}

// An existing folder, or a name ending in '/': FOLDER/{stem}.EXT.
bool is_folder(const std::string& t) {
    std::error_code ec;
    return !t.empty() && (t.back() == '/' || (t != "-" && fs::is_directory(t, ec)));
}

// The output of `input` (tile `udim`, 0 for none) under `tmpl`.
std::string output_for(const std::string& input, int udim, const std::string& tmpl, const std::string& ext) {
    const fs::path in(input);
    std::string t = tmpl;
    if (is_folder(t)) t = (t.back() == '/' ? t : t + "/") + "{stem}." + ext;
    t = replace_all(t, "{stem}", in.stem().string());
    t = replace_all(t, "{name}", in.filename().string());
    t = replace_all(t, "{dir}", in.has_parent_path() ? in.parent_path().string() : ".");
    for (const TokenSpelling& k : kTokens) t = replace_all(t, k.text, tile_text(k.token, udim));
    return t;
}

}  // namespace

bool is_output_template(const std::string& output) {
    return is_folder(output) || has_name_field(output) || output.find("{dir}") != std::string::npos || find_token(output).has_value();
}

std::vector<std::pair<int, std::string>> udim_tiles(const std::string& pattern) {
    const fs::path p(pattern);
    const std::string name = p.filename().string();
    const auto tok = find_token(name);
    if (!tok) return {};
    const std::string head = name.substr(0, tok->at), tail = name.substr(tok->at + tok->size);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::vector<std::pair<int, std::string>> tiles;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string f = it->path().filename().string();
        if (f.size() <= head.size() + tail.size() || f.compare(0, head.size(), head) != 0 ||
            f.compare(f.size() - tail.size(), tail.size(), tail) != 0)
            continue;
        const int tile = parse_tile(tok->token, f.substr(head.size(), f.size() - head.size() - tail.size()));
        if (tile > 0 && tile_text(tok->token, tile) == f.substr(head.size(), f.size() - head.size() - tail.size()))
            tiles.emplace_back(tile, (p.has_parent_path() ? (p.parent_path() / f) : fs::path(f)).string());
    }
    std::sort(tiles.begin(), tiles.end());
    return tiles;
}

std::vector<FileJob> plan_files(const std::vector<std::string>& inputs, const std::string& output, const std::string& ext) {
    if (inputs.empty()) throw UsageError("no input");
    const bool tmpl = is_output_template(output);
    std::vector<FileJob> jobs;
    for (const std::string& in : inputs) {
        if (in == "-" && (inputs.size() > 1 || tmpl))
            throw UsageError("standard input ('-') must be the only input, with a plain output name");
        if (find_token(fs::path(in).parent_path().string()))
            throw UsageError("'" + printable(in) + "': a UDIM token must be in the file name, not the folder");
        if (!find_token(fs::path(in).filename().string())) {
            if (find_token(output))
                throw UsageError("'" + printable(output) + "' holds a UDIM token but '" + printable(in) + "' is no UDIM set");
            jobs.push_back({in, output_for(in, 0, output, ext), "", 0});
            continue;
        }
        if (!find_token(output) && !has_name_field(output) && !is_folder(output))
            throw UsageError("the output of the UDIM set '" + printable(in) + "' must hold <UDIM>, <UVTILE>, %(UDIM)d or {stem}");
        const auto tiles = udim_tiles(in);
        if (tiles.empty()) throw Error(in, "no UDIM tile of this pattern exists");
        for (const auto& [tile, file] : tiles) jobs.push_back({file, output_for(file, tile, output, ext), in, tile});
    }
    std::map<std::string, std::string> seen;  // output (normalized) -> its input
    for (const FileJob& j : jobs) {
        const std::string key = j.output == "-" ? "-" : fs::absolute(j.output).lexically_normal().string();
        const auto [it, fresh] = seen.emplace(key, j.input);
        if (!fresh)
            throw UsageError(fmt::format("'{}' and '{}' both map to the output '{}'", printable(it->second),
                                         printable(j.input), printable(j.output)));
    }
    return jobs;
}

}  // namespace parvo
