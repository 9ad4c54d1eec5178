#pragma once
// Simple line plots (axes, ticks, legend) rendered onto a Canvas.
#include <bml/core/image.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bml {

struct Series {
  std::string name;
  std::vector<double> x, y;
  // Line colour; label_color(index + 1) when unset.
  std::optional<Rgb> color = std::nullopt;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool log_x = false, log_y = false;
  // Y bounds used instead of the data's (then padded as usual), e.g. shared by several panels.
  std::optional<std::pair<double, double>> y_range = std::nullopt;
};

// Draws the plot into the rectangle (x, y, w, h) of the canvas.
void draw_line_plot(Canvas& canvas, const LinePlot& plot, int x, int y, int w, int h);
// Renders one plot to its own PNG.
void write_line_plot(const std::filesystem::path& path, const LinePlot& plot, int width = 800,
                     int height = 500);

}  // namespace bml
