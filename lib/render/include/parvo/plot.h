// parvo/plot.h — a scatter plot as SVG (error against run time) and result tables (Markdown, CSV).
// (layer: render)
//
//   std::vector<parvo::PlotPoint> pts = {{"trilinear", 0.012, 0.031}, {"ewa", 0.09, 0.018}};
//   parvo::write_text("plot.svg", parvo::svg_scatter(pts, {"error vs time", "render s", "RMSE"}));
//   parvo::write_text("table.md", parvo::markdown_table({{"method", "RMSE"}, {"ewa", "0.018"}}));
//
// Pitfalls: log axes drop points that are not positive and finite (listed in the plot's
// caption instead); CSV fields with commas or quotes are quoted.
#pragma once
#include <string>
#include <vector>

namespace parvo {

struct PlotPoint {
    std::string label;
    double x = 0, y = 0;
};

struct PlotOptions {
    std::string title, x_label, y_label;
    bool log_x = true, log_y = true;
    int width = 640, height = 420;
};

std::string svg_scatter(const std::vector<PlotPoint>& points, const PlotOptions& o);

using Table = std::vector<std::vector<std::string>>;  // the first row is the header
std::string markdown_table(const Table& t);
std::string csv_table(const Table& t);

// Writes text atomically (temporary file + rename); "-" is standard output.
void write_text(const std::string& path, const std::string& text);

}  // namespace parvo
