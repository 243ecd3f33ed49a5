// Plots and tables (plot.h): the SVG scatter plot, Markdown and CSV tables.
#include <parvo/plot.h>

#include <catch2/catch.hpp>

using namespace parvo;

TEST_CASE("plots and tables", "[plot]") {
    const std::string svg = svg_scatter({{"a<b", 0.01, 0.1}, {"c", 0.1, 0.01}, {"zero", 0, 1}}, {"t", "x", "y"});
    CHECK(svg.find("<svg") == 0);
    CHECK(svg.find("a&lt;b") != std::string::npos);
    CHECK(svg.find("not plotted") != std::string::npos);  // zero cannot go on a log axis
    CHECK(markdown_table({{"m", "e"}, {"ewa", "0.1"}}) == "| m | e |\n| --- | ---: |\n| ewa | 0.1 |\n");
    CHECK(csv_table({{"a,b", "q\"x"}}) == "\"a,b\",\"q\"\"x\"\n");
}
