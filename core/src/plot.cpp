#include "bml/core/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bml {
namespace {

// Round tick step (1, 2, 5 x 10^k) giving about `target` ticks over span.
double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

std::string tick_text(double v) {
  if (v != 0 && (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-3)) return fmt::format("{:.1e}", v);
  return fmt::format("{:g}", v);
}

}  // namespace

void draw_line_plot(Canvas& c, const LinePlot& p, int x, int y, int w, int h) {
  const Rgb ink{30, 30, 30}, grid{225, 225, 225};
  auto tx = [&](double v) { return p.log_x ? std::log10(std::max(v, 1e-300)) : v; };
  auto ty = [&](double v) { return p.log_y ? std::log10(std::max(v, 1e-300)) : v; };

  // Data bounds over every finite point.
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : p.series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, tx(s.x[i]));
      x1 = std::max(x1, tx(s.x[i]));
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  if (!std::isfinite(x0)) {
    x0 = 0;
    x1 = 1;
    y0 = 0;
    y1 = 1;
  }
  if (p.y_range && std::isfinite(ty(p.y_range->first)) && std::isfinite(ty(p.y_range->second))) {
    y0 = std::min(ty(p.y_range->first), ty(p.y_range->second));
    y1 = std::max(ty(p.y_range->first), ty(p.y_range->second));
  }
  if (x1 - x0 < 1e-12) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  if (y1 - y0 < 1e-12) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  if (!p.log_y && y0 > 0 && y0 < 0.5 * y1) y0 = 0;
  const double pad = 0.05 * (y1 - y0);
  y1 += pad;
  if (y0 != 0 || p.log_y) y0 -= pad;

  const int left = x + 70, right = x + w - 170, top = y + 35, bottom = y + h - 50;
  auto px = [&](double v) { return left + (tx(v) - x0) / (x1 - x0) * (right - left); };
  auto py = [&](double v) { return bottom - (ty(v) - y0) / (y1 - y0) * (bottom - top); };

  // Grid, ticks and labels.
  const double xs = p.log_x ? 1.0 : nice_step(x1 - x0, 6), ys = p.log_y ? 1.0 : nice_step(y1 - y0, 6);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) {
    const double X = left + (v - x0) / (x1 - x0) * (right - left);
    c.line(X, top, X, bottom, grid);
    const std::string t = tick_text(p.log_x ? std::pow(10, v) : v);
    c.text(X - c.text_width(t, 11) / 2, bottom + 16, t, ink, 11);
  }
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9; v += ys) {
    const double Y = bottom - (v - y0) / (y1 - y0) * (bottom - top);
    c.line(left, Y, right, Y, grid);
    const std::string t = tick_text(p.log_y ? std::pow(10, v) : v);
    c.text(left - 6 - c.text_width(t, 11), Y + 4, t, ink, 11);
  }
  c.rect(left, top, right - left, bottom - top, ink, false);
  c.text(x + (w - c.text_width(p.title, 15)) / 2, y + 22, p.title, ink, 15);
  c.text(left + (right - left - c.text_width(p.x_label, 12)) / 2, bottom + 38, p.x_label, ink, 12);
  c.text(x + 4, top - 8, p.y_label, ink, 12);

  // Series with markers, then the legend.
  for (size_t k = 0; k < p.series.size(); ++k) {
    const auto& s = p.series[k];
    const Rgb col = s.color ? *s.color : label_color(static_cast<int>(k) + 1);
    std::vector<double> X, Y;
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      X.push_back(px(s.x[i]));
      Y.push_back(py(s.y[i]));
    }
    c.polyline(X, Y, col, 2.0);
    for (size_t i = 0; i < X.size(); ++i) c.circle(X[i], Y[i], 3.0, col);
    const double ly = top + 14 + 18.0 * static_cast<double>(k);
    c.line(right + 12, ly - 4, right + 32, ly - 4, col, 2.5);
    c.text(right + 38, ly, s.name, ink, 11);
  }
}

void write_line_plot(const std::filesystem::path& path, const LinePlot& plot, int width, int height) {
  Canvas c(width, height);
  draw_line_plot(c, plot, 0, 0, width, height);
  c.write_png(path);
}

}  // namespace bml
