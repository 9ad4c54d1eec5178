#pragma once
// Raster images drawn with cairo and saved as PNG (atomically).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace bml {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// Perceptual colour map (turbo-like) for t in [0, 1]; values outside are clamped.
Rgb colormap(double t);
// A distinct colour per small integer label (0 = grey).
Rgb label_color(int label);

class Canvas {
 public:
  Canvas(int width, int height, Rgb background = {255, 255, 255});
  // Reads a PNG (any colour type, alpha composited over white); InputError naming the file otherwise.
  static Canvas read_png(const std::filesystem::path& path);
  ~Canvas();
  Canvas(Canvas&&) noexcept;
  Canvas& operator=(Canvas&&) noexcept;

  int width() const;
  int height() const;

  void pixel(int x, int y, Rgb c);
  Rgb pixel(int x, int y) const;
  void line(double x0, double y0, double x1, double y1, Rgb c, double width = 1.0);
  void polyline(const std::vector<double>& xs, const std::vector<double>& ys, Rgb c, double width = 1.0);
  void rect(double x, double y, double w, double h, Rgb c, bool fill = true);
  void circle(double x, double y, double radius, Rgb c, bool fill = true);
  // Text with its baseline-left at (x, y); size in pixels.
  void text(double x, double y, const std::string& s, Rgb c, double size = 12.0);
  double text_width(const std::string& s, double size = 12.0) const;
  // Copies another canvas with its top-left corner at (x, y).
  void paste(const Canvas& other, int x, int y);

  // Writes a PNG via a temp file and rename; RuntimeError on failure.
  void write_png(const std::filesystem::path& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bml
