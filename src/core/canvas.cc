#include "g2p/core/canvas.h"
#include "g2p/core/encode.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p {

struct Canvas::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
};

namespace {

void SetColor(cairo_t* cr, const Color& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

// an ARGB32 surface holding `image`, nearest-neighbour ready
cairo_surface_t* ToSurface(const Image& image) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height);
  cairo_surface_flush(s);
  uint8_t* dst = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(dst + size_t(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.at(x, y);
      uint32_t r, g, b;
      if (image.channels >= 3) {
        r = p[0], g = p[1], b = p[2];
      } else {
        r = g = b = p[0];
      }
      row[x] = 0xFF000000u | (r << 16) | (g << 8) | b;
    }
  }
  cairo_surface_mark_dirty(s);
  return s;
}

}  // namespace

namespace {

// the PNG of a surface in memory ("what" names it in an error)
std::string PngBytes(cairo_surface_t* surface, const std::string& what) {
  std::string bytes;
  auto append = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface, append, &bytes);
  if (st != CAIRO_STATUS_SUCCESS) Fail("cannot write PNG '{}': {}", what, cairo_status_to_string(st));
  return bytes;
}

// the PNG encoded in memory, then written by WriteFileAtomic (whose errors name the cause, a full
// disk among them; cairo's file writer only says "error while writing to output stream")
void SaveSurfacePng(cairo_surface_t* surface, const std::string& path) {
  WriteFileAtomic(path, PngBytes(surface, path));
}

}  // namespace

void WritePng(const std::string& path, const Image& image) {
  Require(image.width > 0 && image.height > 0 &&
              image.pixels.size() == size_t(image.width) * image.height * image.channels,
          "cannot write '{}': image of {}x{}x{} has {} bytes", path, image.width, image.height,
          image.channels, image.pixels.size());
  cairo_surface_t* s = ToSurface(image);
  try {
    SaveSurfacePng(s, path);
  } catch (...) {
    cairo_surface_destroy(s);
    throw;
  }
  cairo_surface_destroy(s);
}

std::string EncodePng(const Image& image) {
  Require(image.width > 0 && image.height > 0 &&
              image.pixels.size() == size_t(image.width) * image.height * image.channels,
          "cannot encode PNG: image of {}x{}x{} has {} bytes", image.width, image.height,
          image.channels, image.pixels.size());
  cairo_surface_t* s = ToSurface(image);
  std::string bytes;
  try {
    bytes = PngBytes(s, "in memory");
  } catch (...) {
    cairo_surface_destroy(s);
    throw;
  }
  cairo_surface_destroy(s);
  return bytes;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                       uint8_t(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | (two ? uint32_t(uint8_t(bytes[i + 1])) << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

Image Upscale(const Image& image, int factor) {
  Image out(image.width * factor, image.height * factor, image.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      std::copy_n(image.at(x / factor, y / factor), image.channels, out.at(x, y));
  return out;
}

Image ContactSheet(const std::vector<Image>& images, int columns, int gap, uint8_t background) {
  if (images.empty()) return {};
  const int w = images[0].width, h = images[0].height, c = images[0].channels;
  const int n = static_cast<int>(images.size());
  columns = std::max(1, std::min(columns, n));
  const int rows = (n + columns - 1) / columns;
  Image out(columns * w + (columns + 1) * gap, rows * h + (rows + 1) * gap, c, background);
  for (int i = 0; i < n; ++i) {
    Require(images[i].width == w && images[i].height == h && images[i].channels == c,
            "contact sheet: image {} is {}x{}x{}, expected {}x{}x{}", i, images[i].width,
            images[i].height, images[i].channels, w, h, c);
    const int ox = gap + (i % columns) * (w + gap), oy = gap + (i / columns) * (h + gap);
    for (int y = 0; y < h; ++y) std::copy_n(images[i].at(0, y), size_t(w) * c, out.at(ox, oy + y));
  }
  return out;
}

Canvas::Canvas(int width, int height) : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  Require(width > 0 && height > 0, "canvas size must be positive, got {}x{}", width, height);
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  impl_->cr = cairo_create(impl_->surface);
  Clear({1, 1, 1, 1});
}

Canvas::~Canvas() {
  cairo_destroy(impl_->cr);
  cairo_surface_destroy(impl_->surface);
}

void Canvas::SetView(double x0, double y0, double x1, double y1, double px, double py, double pw,
                     double ph) {
  const double sx = pw / std::max(1e-9, x1 - x0), sy = ph / std::max(1e-9, y1 - y0);
  scale_ = std::min(sx, sy);
  // centre the world rectangle in the pixel rectangle
  x0_ = x0;
  y0_ = y0;
  px_ = px + 0.5 * (pw - scale_ * (x1 - x0));
  py_ = py + ph - 0.5 * (ph - scale_ * (y1 - y0));
}

void Canvas::SetView(double x0, double y0, double x1, double y1, double margin_px) {
  SetView(x0, y0, x1, y1, margin_px, margin_px, width_ - 2 * margin_px, height_ - 2 * margin_px);
}

Eigen::Vector2d Canvas::ToPixel(const Eigen::Vector2d& p) const {
  return {px_ + scale_ * (p.x() - x0_), py_ - scale_ * (p.y() - y0_)};
}

void Canvas::Clear(Color c) {
  SetColor(impl_->cr, c);
  cairo_paint(impl_->cr);
}

void Canvas::Line(double x0, double y0, double x1, double y1, Color c, double w) {
  cairo_t* cr = impl_->cr;
  SetColor(cr, c);
  cairo_set_line_width(cr, w);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

void Canvas::Rect(double x, double y, double w, double h, Color fill) {
  SetColor(impl_->cr, fill);
  cairo_rectangle(impl_->cr, x, y, w, h);
  cairo_fill(impl_->cr);
}

void Canvas::RectOutline(double x, double y, double w, double h, Color c, double lw) {
  SetColor(impl_->cr, c);
  cairo_set_line_width(impl_->cr, lw);
  cairo_rectangle(impl_->cr, x, y, w, h);
  cairo_stroke(impl_->cr);
}

void Canvas::Circle(double x, double y, double r, Color fill) {
  SetColor(impl_->cr, fill);
  cairo_new_sub_path(impl_->cr);
  cairo_arc(impl_->cr, x, y, r, 0, 2 * std::numbers::pi);
  cairo_fill(impl_->cr);
}

void Canvas::CircleOutline(double x, double y, double r, Color c, double lw) {
  SetColor(impl_->cr, c);
  cairo_set_line_width(impl_->cr, lw);
  cairo_new_sub_path(impl_->cr);
  cairo_arc(impl_->cr, x, y, r, 0, 2 * std::numbers::pi);
  cairo_stroke(impl_->cr);
}

void Canvas::Text(double x, double y, const std::string& text, double size, Color c, bool bold) {
  cairo_t* cr = impl_->cr;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  SetColor(cr, c);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

void Canvas::DrawImage(const Image& image, double x, double y, double w, double h) {
  if (image.width <= 0 || image.height <= 0) return;
  cairo_t* cr = impl_->cr;
  cairo_surface_t* s = ToSurface(image);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_scale(cr, w / image.width, h / image.height);
  cairo_set_source_surface(cr, s, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_rectangle(cr, 0, 0, image.width, image.height);
  cairo_fill(cr);
  cairo_restore(cr);
  cairo_surface_destroy(s);
}

void Canvas::WorldPolyline(const std::vector<Eigen::Vector2d>& pts, Color c, double w, bool dashed) {
  if (pts.size() < 2) return;
  cairo_t* cr = impl_->cr;
  SetColor(cr, c);
  cairo_set_line_width(cr, w);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (dashed) {
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0);
  }
  const Eigen::Vector2d p0 = ToPixel(pts[0]);
  cairo_move_to(cr, p0.x(), p0.y());
  for (size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d p = ToPixel(pts[i]);
    cairo_line_to(cr, p.x(), p.y());
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

void Canvas::WorldCircle(const Eigen::Vector2d& p, double r, Color fill) {
  const Eigen::Vector2d q = ToPixel(p);
  Circle(q.x(), q.y(), std::max(0.5, r * scale_), fill);
}

void Canvas::WorldCircleOutline(const Eigen::Vector2d& p, double r, Color c, double w) {
  const Eigen::Vector2d q = ToPixel(p);
  CircleOutline(q.x(), q.y(), std::max(0.5, r * scale_), c, w);
}

void Canvas::WorldArrow(const Eigen::Vector2d& from, const Eigen::Vector2d& to, Color c, double w) {
  const Eigen::Vector2d a = ToPixel(from), b = ToPixel(to);
  Line(a.x(), a.y(), b.x(), b.y(), c, w);
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d n(-d.y(), d.x());
  const double head = 4.0 + 2.0 * w;
  const Eigen::Vector2d l = b - head * d + 0.5 * head * n, r = b - head * d - 0.5 * head * n;
  cairo_t* cr = impl_->cr;
  SetColor(cr, c);
  cairo_move_to(cr, b.x(), b.y());
  cairo_line_to(cr, l.x(), l.y());
  cairo_line_to(cr, r.x(), r.y());
  cairo_close_path(cr);
  cairo_fill(cr);
}

void Canvas::WorldPolygon(const std::vector<Eigen::Vector2d>& pts, Color fill) {
  if (pts.size() < 3) return;
  cairo_t* cr = impl_->cr;
  SetColor(cr, fill);
  const Eigen::Vector2d p0 = ToPixel(pts[0]);
  cairo_move_to(cr, p0.x(), p0.y());
  for (size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d p = ToPixel(pts[i]);
    cairo_line_to(cr, p.x(), p.y());
  }
  cairo_close_path(cr);
  cairo_fill(cr);
}

void Canvas::WorldImage(const Image& image, double x0, double y0, double x1, double y1) {
  const Eigen::Vector2d a = ToPixel({x0, y1}), b = ToPixel({x1, y0});
  DrawImage(image, a.x(), a.y(), b.x() - a.x(), b.y() - a.y());
}

void Canvas::SavePng(const std::string& path) const {
  cairo_surface_flush(impl_->surface);
  SaveSurfacePng(impl_->surface, path);
}

Image Canvas::ToImage() const {
  cairo_surface_flush(impl_->surface);
  Image out(width_, height_, 3);
  const uint8_t* src = cairo_image_surface_get_data(impl_->surface);
  const int stride = cairo_image_surface_get_stride(impl_->surface);
  for (int y = 0; y < height_; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(src + size_t(y) * stride);
    for (int x = 0; x < width_; ++x) {
      uint8_t* p = out.at(x, y);
      p[0] = (row[x] >> 16) & 0xFF;
      p[1] = (row[x] >> 8) & 0xFF;
      p[2] = row[x] & 0xFF;
    }
  }
  return out;
}

Color Colormap(double t) {
  // viridis, sampled at 5 points and interpolated linearly
  static constexpr double kStops[5][3] = {{0.267, 0.005, 0.329},
                                          {0.229, 0.322, 0.546},
                                          {0.128, 0.567, 0.551},
                                          {0.369, 0.789, 0.383},
                                          {0.993, 0.906, 0.144}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  return {kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0]),
          kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1]),
          kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2]), 1.0};
}

}  // namespace g2p
