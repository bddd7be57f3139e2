#pragma once
/// A small drawing surface over cairo for the project's figures (PNG and SVG), plus raw image
/// output. World-to-pixel mapping is explicit: SetView() maps a world rectangle into the canvas
/// (y up, so maps look like maps), and the World* methods take world coordinates in metres.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace g2p {

struct Color {
  double r = 0, g = 0, b = 0, a = 1;
  static Color Rgb(int r, int g, int b, double a = 1.0) { return {r / 255.0, g / 255.0, b / 255.0, a}; }
};

/// A row-major 8-bit image with `channels` interleaved (1 gray, 3 RGB, 4 RGBA); row 0 is the top.
struct Image {
  int width = 0, height = 0, channels = 3;
  std::vector<uint8_t> pixels;
  Image() = default;
  Image(int w, int h, int c, uint8_t fill = 0) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, fill) {}
  uint8_t* at(int x, int y) { return &pixels[(size_t(y) * width + x) * channels]; }
  const uint8_t* at(int x, int y) const { return &pixels[(size_t(y) * width + x) * channels]; }
};

/// Writes an Image as PNG atomically (temporary name + rename). Throws g2p::Error naming the path.
void WritePng(const std::string& path, const Image& image);
/// Nearest-neighbour upscaling by an integer factor (to look at 64x64 frames).
Image Upscale(const Image& image, int factor);
/// Places images side by side in a grid of `columns` with `gap` pixels of `background`.
Image ContactSheet(const std::vector<Image>& images, int columns, int gap = 2, uint8_t background = 255);

class Canvas {
 public:
  enum class Format { kPng, kSvg };
  /// An ARGB canvas `width` x `height` pixels, filled white.
  Canvas(int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  /// Maps the world rectangle [x0, x1] x [y0, y1] into the pixel rectangle (px, py, pw, ph), keeping
  /// the aspect ratio (centred). World y grows upward on the canvas.
  void SetView(double x0, double y0, double x1, double y1, double px, double py, double pw, double ph);
  void SetView(double x0, double y0, double x1, double y1, double margin_px = 20);
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p_W) const;
  double ToPixelLength(double metres) const { return metres * scale_; }

  // pixel-space drawing
  void Clear(Color c);
  void Line(double x0, double y0, double x1, double y1, Color c, double width_px = 1.0);
  void Rect(double x, double y, double w, double h, Color fill);
  void RectOutline(double x, double y, double w, double h, Color c, double width_px = 1.0);
  void Circle(double x, double y, double r_px, Color fill);
  void CircleOutline(double x, double y, double r_px, Color c, double width_px = 1.0);
  /// Text with its baseline-left at (x, y); `size_px` font size.
  void Text(double x, double y, const std::string& text, double size_px = 12, Color c = {},
            bool bold = false);
  /// Draws an Image scaled into the pixel rectangle (nearest neighbour).
  void DrawImage(const Image& image, double x, double y, double w, double h);

  // world-space drawing (after SetView)
  void WorldPolyline(const std::vector<Eigen::Vector2d>& pts, Color c, double width_px = 1.5,
                     bool dashed = false);
  void WorldCircle(const Eigen::Vector2d& p, double r_m, Color fill);
  void WorldCircleOutline(const Eigen::Vector2d& p, double r_m, Color c, double width_px = 1.0);
  void WorldArrow(const Eigen::Vector2d& from, const Eigen::Vector2d& to, Color c, double width_px = 1.5);
  void WorldPolygon(const std::vector<Eigen::Vector2d>& pts, Color fill);
  /// Draws an Image covering the world rectangle [x0,x1]x[y0,y1] (row 0 at y1).
  void WorldImage(const Image& image, double x0, double y0, double x1, double y1);

  /// Saves as PNG (atomic). Throws g2p::Error naming the path.
  void SavePng(const std::string& path) const;
  /// The canvas pixels as an RGB Image.
  Image ToImage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
  double x0_ = 0, y0_ = 0, scale_ = 1, px_ = 0, py_ = 0;
};

/// Colour for a value in [0, 1] on a perceptual (viridis-like) map.
Color Colormap(double t);

}  // namespace g2p
