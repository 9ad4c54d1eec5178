#include "bml/core/image.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"

namespace bml {

struct Canvas::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  ~Impl() {
    if (cr) cairo_destroy(cr);
    if (surface) cairo_surface_destroy(surface);
  }
  void color(Rgb c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }
};

Rgb colormap(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  // Polynomial fit of Google's turbo colour map.
  const double r =
      0.13572138 +
      t * (4.61539260 + t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
  const double g =
      0.09140261 +
      t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
  const double b =
      0.10667330 +
      t * (12.64194608 + t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
  auto q = [](double v) { return static_cast<uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); };
  return {q(r), q(g), q(b)};
}

Rgb label_color(int label) {
  static const Rgb table[] = {{150, 150, 150}, {228, 26, 28},  {55, 126, 184},  {77, 175, 74},
                              {152, 78, 163},  {255, 127, 0},  {166, 86, 40},   {247, 129, 191},
                              {0, 170, 170},   {200, 200, 40}, {100, 100, 255}, {40, 40, 40}};
  if (label <= 0) return table[0];
  return table[1 + (label - 1) % 11];
}

Canvas::Canvas(int width, int height, Rgb background) : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0 || width > 32768 || height > 32768)
    throw RuntimeError("canvas: invalid size " + std::to_string(width) + "x" + std::to_string(height));
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  impl_->cr = cairo_create(impl_->surface);
  impl_->color(background);
  cairo_paint(impl_->cr);
}

Canvas Canvas::read_png(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0)
    throw InputError(path.string() + ": not a PNG file");
  // Decode from memory so a read error names this file rather than cairo's stdio.
  struct Source {
    const std::string* bytes;
    size_t offset;
  } source{&bytes, 0};
  auto reader = [](void* closure, unsigned char* data, unsigned int len) -> cairo_status_t {
    auto* s = static_cast<Source*>(closure);
    if (s->offset + len > s->bytes->size()) return CAIRO_STATUS_READ_ERROR;
    std::memcpy(data, s->bytes->data() + s->offset, len);
    s->offset += len;
    return CAIRO_STATUS_SUCCESS;
  };
  cairo_surface_t* png = cairo_image_surface_create_from_png_stream(reader, &source);
  if (cairo_surface_status(png) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(png));
    cairo_surface_destroy(png);
    throw InputError(path.string() + ": cannot decode PNG: " + why);
  }
  // Composite over a white canvas of the same size.
  const int w = cairo_image_surface_get_width(png), h = cairo_image_surface_get_height(png);
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768) {
    cairo_surface_destroy(png);
    throw InputError(path.string() + ": unsupported PNG size " + std::to_string(w) + "x" + std::to_string(h));
  }
  Canvas canvas(w, h);
  cairo_set_source_surface(canvas.impl_->cr, png, 0, 0);
  cairo_paint(canvas.impl_->cr);
  cairo_surface_destroy(png);
  return canvas;
}

Canvas::~Canvas() = default;
Canvas::Canvas(Canvas&&) noexcept = default;
Canvas& Canvas::operator=(Canvas&&) noexcept = default;

int Canvas::width() const {
  return cairo_image_surface_get_width(impl_->surface);
}
int Canvas::height() const {
  return cairo_image_surface_get_height(impl_->surface);
}

void Canvas::pixel(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width() || y >= height()) return;
  cairo_surface_flush(impl_->surface);
  unsigned char* data = cairo_image_surface_get_data(impl_->surface);
  const int stride = cairo_image_surface_get_stride(impl_->surface);
  auto* px = reinterpret_cast<uint32_t*>(data + y * stride) + x;
  *px = (uint32_t{c.r} << 16) | (uint32_t{c.g} << 8) | c.b;
  cairo_surface_mark_dirty_rectangle(impl_->surface, x, y, 1, 1);
}

Rgb Canvas::pixel(int x, int y) const {
  if (x < 0 || y < 0 || x >= width() || y >= height()) return {};
  cairo_surface_flush(impl_->surface);
  const unsigned char* data = cairo_image_surface_get_data(impl_->surface);
  const int stride = cairo_image_surface_get_stride(impl_->surface);
  const uint32_t v = *(reinterpret_cast<const uint32_t*>(data + y * stride) + x);
  return {static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v)};
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, double w) {
  impl_->color(c);
  cairo_set_line_width(impl_->cr, w);
  cairo_move_to(impl_->cr, x0, y0);
  cairo_line_to(impl_->cr, x1, y1);
  cairo_stroke(impl_->cr);
}

void Canvas::polyline(const std::vector<double>& xs, const std::vector<double>& ys, Rgb c, double w) {
  const size_t n = std::min(xs.size(), ys.size());
  if (n < 2) return;
  impl_->color(c);
  cairo_set_line_width(impl_->cr, w);
  cairo_set_line_join(impl_->cr, CAIRO_LINE_JOIN_ROUND);
  cairo_move_to(impl_->cr, xs[0], ys[0]);
  for (size_t i = 1; i < n; ++i) cairo_line_to(impl_->cr, xs[i], ys[i]);
  cairo_stroke(impl_->cr);
}

void Canvas::rect(double x, double y, double w, double h, Rgb c, bool fill) {
  impl_->color(c);
  cairo_rectangle(impl_->cr, x, y, w, h);
  if (fill)
    cairo_fill(impl_->cr);
  else
    cairo_stroke(impl_->cr);
}

void Canvas::circle(double x, double y, double radius, Rgb c, bool fill) {
  impl_->color(c);
  cairo_new_sub_path(impl_->cr);
  cairo_arc(impl_->cr, x, y, radius, 0, 2 * M_PI);
  if (fill)
    cairo_fill(impl_->cr);
  else
    cairo_stroke(impl_->cr);
}

void Canvas::text(double x, double y, const std::string& s, Rgb c, double size) {
  impl_->color(c);
  cairo_select_font_face(impl_->cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(impl_->cr, size);
  cairo_move_to(impl_->cr, x, y);
  cairo_show_text(impl_->cr, s.c_str());
}

double Canvas::text_width(const std::string& s, double size) const {
  cairo_select_font_face(impl_->cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(impl_->cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(impl_->cr, s.c_str(), &ext);
  return ext.x_advance;
}

void Canvas::paste(const Canvas& other, int x, int y) {
  cairo_surface_flush(other.impl_->surface);
  cairo_set_source_surface(impl_->cr, other.impl_->surface, x, y);
  cairo_paint(impl_->cr);
}

void Canvas::write_png(const std::filesystem::path& path) const {
  cairo_surface_flush(impl_->surface);
  std::string bytes;
  auto sink = [](void* closure, const unsigned char* data, unsigned int len) -> cairo_status_t {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), len);
    return CAIRO_STATUS_SUCCESS;
  };
  if (cairo_surface_write_to_png_stream(impl_->surface, sink, &bytes) != CAIRO_STATUS_SUCCESS)
    throw RuntimeError(path.string() + ": PNG encoding failed");
  write_file_atomic(path, bytes);
}

}  // namespace bml
