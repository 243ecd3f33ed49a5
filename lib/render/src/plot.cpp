#include <parvo/error.h>
#include <parvo/io.h>
#include <parvo/plot.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace parvo {

namespace {

std::string escape_xml(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<') out += "&lt;";
        else if (c == '>') out += "&gt;";
        else if (c == '&') out += "&amp;";
        else if (c == '"') out += "&quot;";
        else out += c;
    }
    return out;
}

// An axis: maps data to [0, 1], with tick values (decades on log axes).
struct Axis {
    bool log = true;
    double lo = 0, hi = 1;
    double map(double v) const {
        const double a = log ? std::log10(v) : v;
        return hi > lo ? (a - lo) / (hi - lo) : 0.5;
    }
    std::vector<double> ticks() const {
        std::vector<double> t;
        if (log) {
            for (double e = std::floor(lo); e <= std::ceil(hi) + 1e-9; ++e)
                for (double m : {1.0, 2.0, 5.0})
                    if (const double v = m * std::pow(10.0, e); std::log10(v) >= lo - 1e-9 && std::log10(v) <= hi + 1e-9)
                        t.push_back(v);
        } else {
            const double step = std::pow(10.0, std::floor(std::log10(std::max(hi - lo, 1e-300)))) / 2;
            for (double v = std::ceil(lo / step) * step; v <= hi + 1e-12; v += step) t.push_back(v);
        }
        return t;
    }
};

Axis make_axis(const std::vector<double>& v, bool log) {
    Axis a;
    a.log = log;
    if (v.empty()) return a;
    double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
    if (log) lo = std::log10(lo), hi = std::log10(hi);
    const double pad = hi > lo ? 0.08 * (hi - lo) : (log ? 0.5 : std::max(std::abs(lo) * 0.1, 1e-12));
    a.lo = lo - pad;
    a.hi = hi + pad;
    return a;
}

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

}  // namespace

std::string svg_scatter(const std::vector<PlotPoint>& points, const PlotOptions& o) {
    std::vector<PlotPoint> kept;
    std::string dropped;
    for (const PlotPoint& p : points) {
        if (usable(p.x, o.log_x) && usable(p.y, o.log_y)) kept.push_back(p);
        else dropped += (dropped.empty() ? "" : ", ") + p.label;
    }
    std::vector<double> xs, ys;
    for (const PlotPoint& p : kept) xs.push_back(p.x), ys.push_back(p.y);
    const Axis ax = make_axis(xs, o.log_x), ay = make_axis(ys, o.log_y);
    const double left = 80, right = 30, top = 40, bottom = 60;
    const double pw = o.width - left - right, ph = o.height - top - bottom;
    auto X = [&](double v) { return left + ax.map(v) * pw; };
    auto Y = [&](double v) { return top + (1 - ay.map(v)) * ph; };
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
        "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        o.width, o.height, o.width, o.height);
    s += fmt::format("<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n", o.width / 2,
                     escape_xml(o.title));
    for (double t : ax.ticks())
        s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#ddd\"/>"
                         "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4:g}</text>\n",
                         X(t), top, top + ph, top + ph + 16, t);
    for (double t : ay.ticks())
        s += fmt::format("<line x1=\"{1}\" y1=\"{0:.1f}\" x2=\"{2}\" y2=\"{0:.1f}\" stroke=\"#ddd\"/>"
                         "<text x=\"{3}\" y=\"{0:.1f}\" text-anchor=\"end\" dominant-baseline=\"middle\">{4:g}</text>\n",
                         Y(t), left, left + pw, left - 6, t);
    s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", left,
                     top, pw, ph);
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}{}</text>\n", left + pw / 2, o.height - 22,
                     escape_xml(o.x_label), o.log_x ? " (log)" : "");
    s += fmt::format("<text transform=\"translate(18 {}) rotate(-90)\" text-anchor=\"middle\">{}{}</text>\n",
                     top + ph / 2, escape_xml(o.y_label), o.log_y ? " (log)" : "");
    for (const PlotPoint& p : kept)
        s += fmt::format("<circle cx=\"{0:.1f}\" cy=\"{1:.1f}\" r=\"4\" fill=\"#c0392b\"/>"
                         "<text x=\"{2:.1f}\" y=\"{3:.1f}\">{4}</text>\n",
                         X(p.x), Y(p.y), X(p.x) + 7, Y(p.y) - 6, escape_xml(p.label));
    if (!dropped.empty())
        s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"10\">not plotted (no positive value): {}</text>\n",
                         left, o.height - 6, escape_xml(dropped));
    return s + "</svg>\n";
}

std::string markdown_table(const Table& t) {
    std::string s;
    for (std::size_t r = 0; r < t.size(); ++r) {
        s += "|";
        for (const std::string& c : t[r]) s += " " + c + " |";
        s += "\n";
        if (r == 0) {
            s += "|";
            for (std::size_t c = 0; c < t[0].size(); ++c) s += c == 0 ? " --- |" : " ---: |";
            s += "\n";
        }
    }
    return s;
}

std::string csv_table(const Table& t) {
    std::string s;
    for (const auto& row : t) {
        for (std::size_t c = 0; c < row.size(); ++c) {
            const std::string& f = row[c];
            if (c) s += ",";
            if (f.find_first_of(",\"\n") == std::string::npos) {
                s += f;
            } else {
                s += "\"";
                for (char ch : f) s += ch == '"' ? std::string("\"\"") : std::string(1, ch);
                s += "\"";
            }
        }
        s += "\n";
    }
    return s;
}

void write_text(const std::string& path, const std::string& text) {
    AtomicOutput out(path, "txt");
    {
        std::ofstream f(out.path(), std::ios::binary);
        f << text;
        if (!f) throw Error(path, "cannot write");
    }
    out.commit();
}

}  // namespace parvo
