#pragma once
// Line plots of a batch's figures against a swept parameter, as PNG (summary.html shows them).
// Drawn with VTK's charts offscreen, as snapshots are, so it needs rendering and an X display.
#include <filesystem>
#include <string>
#include <vector>

namespace actuate {

struct PlotSeries {
  std::string name;        // the legend's entry
  std::vector<double> x, y;
};

// One chart, a line with markers per series (sorted by x), written atomically to `png`.
// With xCategories (a swept value that is not a number: a method, a rule), each x is an index
// into them, the axis is labelled with their names, and the series are markers without lines
// (the categories have no order to draw a line along). Throws Error without a display.
void renderLinePlot(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                    std::vector<PlotSeries> series, const std::filesystem::path& png,
                    int width = 640, int height = 400,
                    const std::vector<std::string>& xCategories = {});

}  // namespace actuate
