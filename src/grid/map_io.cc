#include "g2p/grid/map_io.h"

#include <cairo.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p::grid {
namespace {

namespace fs = std::filesystem;

// an 8-bit gray image, row 0 at the top
struct Gray {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
};

// "file:line" of a YAML node (yaml-cpp counts lines from 0)
std::string Where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return file;
  return fmt::format("{}:{}", file, mark.line + 1);
}

double ReadDouble(const std::string& file, const YAML::Node& node, const char* key) {
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    Fail("{}: key '{}' must be a number, got '{}'", Where(file, node), key,
         node.IsScalar() ? node.Scalar() : std::string("a non-scalar"));
  }
}

// PGM header tokens are separated by whitespace; '#' starts a comment up to the end of the line
bool NextToken(const std::string& s, size_t* pos, std::string* token) {
  size_t i = *pos;
  for (;;) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i < s.size() && s[i] == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    break;
  }
  if (i >= s.size()) return false;
  const size_t start = i;
  while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i])) && s[i] != '#') ++i;
  *token = s.substr(start, i - start);
  *pos = i;
  return true;
}

int ParsePositive(const std::string& path, const std::string& token, const char* what) {
  size_t used = 0;
  long value = 0;
  try {
    value = std::stol(token, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  Require(used == token.size() && value > 0 && value < (1L << 24),
          "{}: bad PGM header: {} must be a positive integer, got '{}'", path, what, token);
  return int(value);
}

// binary (P5) or ascii (P2) 8-bit PGM; maxval < 255 is rescaled to 0..255
Gray ReadPgm(const std::string& path, const std::string& bytes) {
  size_t pos = 0;
  std::string magic, tw, th, tm;
  Require(NextToken(bytes, &pos, &magic) && (magic == "P5" || magic == "P2"),
          "{}: bad PGM header: expected magic P5 or P2, got '{}'", path, magic.substr(0, 8));
  Require(NextToken(bytes, &pos, &tw) && NextToken(bytes, &pos, &th) && NextToken(bytes, &pos, &tm),
          "{}: bad PGM header: missing width, height or maxval", path);
  Gray img;
  img.width = ParsePositive(path, tw, "width");
  img.height = ParsePositive(path, th, "height");
  const int maxval = ParsePositive(path, tm, "maxval");
  Require(maxval <= 255, "{}: bad PGM header: maxval {} is not 8-bit (must be <= 255)", path,
          maxval);
  const size_t count = size_t(img.width) * img.height;
  img.pixels.resize(count);
  auto rescale = [maxval](int p) {
    return uint8_t(maxval == 255 ? p : (p * 255 + maxval / 2) / maxval);
  };
  if (magic == "P5") {
    // exactly one whitespace byte separates maxval from the pixels
    Require(pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos])),
            "{}: bad PGM header: no whitespace after maxval", path);
    ++pos;
    const size_t have = bytes.size() - pos;
    Require(have == count, "{}: wrong pixel count: a {} x {} P5 image needs {} bytes, found {}{}",
            path, img.width, img.height, count, have, have < count ? " (truncated)" : "");
    for (size_t i = 0; i < count; ++i) {
      const int p = static_cast<unsigned char>(bytes[pos + i]);
      Require(p <= maxval, "{}: pixel {} is {}, above maxval {}", path, i, p, maxval);
      img.pixels[i] = rescale(p);
    }
  } else {
    std::string token;
    size_t i = 0;
    for (; i < count && NextToken(bytes, &pos, &token); ++i) {
      size_t used = 0;
      int p = -1;
      try {
        p = std::stoi(token, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      Require(used == token.size() && p >= 0 && p <= maxval,
              "{}: pixel {} is '{}', not an integer in [0, {}]", path, i, token, maxval);
      img.pixels[i] = rescale(p);
    }
    const bool extra = NextToken(bytes, &pos, &token);
    Require(i == count && !extra,
            "{}: wrong pixel count: a {} x {} P2 image needs {} values, found {}{}", path,
            img.width, img.height, count, extra ? "more" : std::to_string(i),
            i < count ? " (truncated)" : "");
  }
  return img;
}

// PNG through cairo: the mean of the colour channels (alpha is ignored)
Gray ReadPng(const std::string& path) {
  cairo_surface_t* surface = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    Fail("{}: cannot read PNG: {}", path, cairo_status_to_string(status));
  }
  cairo_surface_flush(surface);
  Gray img;
  img.width = cairo_image_surface_get_width(surface);
  img.height = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const cairo_format_t format = cairo_image_surface_get_format(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  img.pixels.resize(size_t(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      uint8_t gray = 0;
      if (format == CAIRO_FORMAT_ARGB32 || format == CAIRO_FORMAT_RGB24) {
        const uint32_t px = reinterpret_cast<const uint32_t*>(data + size_t(y) * stride)[x];
        const int a = format == CAIRO_FORMAT_ARGB32 ? int(px >> 24) : 255;
        int r = (px >> 16) & 255, g = (px >> 8) & 255, b = px & 255;
        // cairo premultiplies alpha
        if (a > 0 && a < 255) r = r * 255 / a, g = g * 255 / a, b = b * 255 / a;
        gray = uint8_t((r + g + b + 1) / 3);
      } else if (format == CAIRO_FORMAT_A8) {
        gray = data[size_t(y) * stride + x];
      } else {
        cairo_surface_destroy(surface);
        Fail("{}: unsupported PNG pixel format", path);
      }
      img.pixels[size_t(y) * img.width + x] = gray;
    }
  }
  cairo_surface_destroy(surface);
  return img;
}

MapMode ParseMode(const std::string& file, const YAML::Node& node) {
  const std::string mode = node.IsScalar() ? node.Scalar() : "";
  if (mode == "trinary") return MapMode::kTrinary;
  if (mode == "scale") return MapMode::kScale;
  if (mode == "raw") return MapMode::kRaw;
  Fail("{}: key 'mode' must be trinary, scale or raw, got '{}'", Where(file, node), mode);
}

bool ParseNegate(const std::string& file, const YAML::Node& node) {
  const std::string s = node.IsScalar() ? node.Scalar() : "";
  if (s == "0" || s == "false" || s == "False") return false;
  if (s == "1" || s == "true" || s == "True") return true;
  Fail("{}: key 'negate' must be 0 or 1, got '{}'", Where(file, node), s);
}

void CheckThresholds(const std::string& where, double occupied, double free) {
  Require(std::isfinite(occupied) && occupied >= 0.0 && occupied <= 1.0,
          "{}: key 'occupied_thresh' must be in [0, 1], got {}", where, occupied);
  Require(std::isfinite(free) && free >= 0.0 && free <= 1.0,
          "{}: key 'free_thresh' must be in [0, 1], got {}", where, free);
  Require(free < occupied, "{}: key 'free_thresh' ({}) must be below occupied_thresh ({})", where,
          free, occupied);
}

// the inside of a double-quoted YAML string
std::string QuoteBody(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// the map YAML at `yaml_path`, parsed; throws unless it is a mapping
YAML::Node LoadMapYaml(const std::string& yaml_path) {
  const std::string text = ReadFile(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    Fail("{}:{}: malformed YAML: {}", yaml_path, e.mark.line + 1, e.msg);
  }
  Require(root.IsMap(), "{}: a map YAML must be a mapping with keys image, resolution, origin",
          yaml_path);
  return root;
}

// the optional keys negate, occupied_thresh, free_thresh and mode into `meta` (thresholds
// checked)
void ReadOptionalKeys(const YAML::Node& root, const std::string& yaml_path, MapMetadata* meta) {
  if (const YAML::Node n = root["negate"]; n.IsDefined() && !n.IsNull()) {
    meta->negate = ParseNegate(yaml_path, n);
  }
  std::string threshold_where = yaml_path;
  if (const YAML::Node n = root["occupied_thresh"]; n.IsDefined() && !n.IsNull()) {
    meta->occupied_thresh = ReadDouble(yaml_path, n, "occupied_thresh");
    threshold_where = Where(yaml_path, n);
  }
  if (const YAML::Node n = root["free_thresh"]; n.IsDefined() && !n.IsNull()) {
    meta->free_thresh = ReadDouble(yaml_path, n, "free_thresh");
    if (!(meta->free_thresh >= 0.0 && meta->free_thresh <= 1.0))
      threshold_where = Where(yaml_path, n);
  }
  CheckThresholds(threshold_where, meta->occupied_thresh, meta->free_thresh);
  if (const YAML::Node n = root["mode"]; n.IsDefined() && !n.IsNull()) {
    meta->mode = ParseMode(yaml_path, n);
  }
}

// the metadata of the map YAML `root`; *image is its 'image' node (for error locations)
MapMetadata ReadMetadata(const YAML::Node& root, const std::string& yaml_path, YAML::Node* image) {
  auto required = [&](const char* key) {
    const YAML::Node node = root[key];
    Require(node.IsDefined() && !node.IsNull(), "{}: missing key '{}'", yaml_path, key);
    return node;
  };
  MapMetadata meta;
  *image = required("image");
  Require(image->IsScalar() && !image->Scalar().empty(), "{}: key 'image' must be a file name",
          Where(yaml_path, *image));
  meta.image = image->Scalar();
  const YAML::Node resolution = required("resolution");
  meta.resolution = ReadDouble(yaml_path, resolution, "resolution");
  Require(std::isfinite(meta.resolution) && meta.resolution > 0.0,
          "{}: key 'resolution' must be > 0, got {}", Where(yaml_path, resolution),
          meta.resolution);
  const YAML::Node origin = required("origin");
  Require(origin.IsSequence() && origin.size() == 3, "{}: key 'origin' must be a list [x, y, yaw]",
          Where(yaml_path, origin));
  meta.origin =
      Pose2(ReadDouble(yaml_path, origin[0], "origin"), ReadDouble(yaml_path, origin[1], "origin"),
            ReadDouble(yaml_path, origin[2], "origin"));
  Require(meta.origin.IsFinite(), "{}: key 'origin' must be finite", Where(yaml_path, origin));
  ReadOptionalKeys(root, yaml_path, &meta);
  return meta;
}

// the map image (PNG or PGM) named by `meta`, relative to the YAML's folder
Gray ReadMapImage(const MapMetadata& meta, const std::string& yaml_path,
                  const YAML::Node& image) {
  fs::path image_path(meta.image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  const std::string ipath = image_path.string();
  std::error_code error;  // the throwing overload would escape on a name that is too long
  const bool found = fs::is_regular_file(image_path, error);
  Require(found, "{}: key 'image': image file '{}' does not exist{}", Where(yaml_path, image),
          ipath, error ? " (" + error.message() + ")" : "");
  std::string ext = image_path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  Gray img;
  if (ext == ".png") {
    img = ReadPng(ipath);
  } else {
    img = ReadPgm(ipath, ReadFile(ipath));
  }
  return img;
}

// the grid of `img` with map_server semantics, flipping rows: image row 0 is the grid's top
// (highest y) row
OccupancyGrid GridFromImage(const Gray& img, const MapMetadata& meta) {
  OccupancyGrid grid(img.width, img.height, meta.resolution, meta.origin, OccupancyGrid::kUnknown);
  for (int row = 0; row < img.height; ++row) {
    const int cy = img.height - 1 - row;
    for (int cx = 0; cx < img.width; ++cx) {
      const int pixel = img.pixels[size_t(row) * img.width + cx];
      int8_t value = OccupancyGrid::kUnknown;
      if (meta.mode == MapMode::kRaw) {
        value = pixel <= 100 ? int8_t(pixel) : OccupancyGrid::kUnknown;
      } else {
        const double p = meta.negate ? pixel / 255.0 : (255 - pixel) / 255.0;
        if (p > meta.occupied_thresh) {
          value = OccupancyGrid::kOccupied;
        } else if (p < meta.free_thresh) {
          value = OccupancyGrid::kFree;
        } else if (meta.mode == MapMode::kScale) {
          value = int8_t(std::lround(99.0 * (p - meta.free_thresh) /
                                     (meta.occupied_thresh - meta.free_thresh)));
        }
      }
      grid.at(cx, cy) = value;
    }
  }
  return grid;
}

}  // namespace

OccupancyGrid LoadMap(const std::string& yaml_path, MapMetadata* metadata) {
  const YAML::Node root = LoadMapYaml(yaml_path);
  YAML::Node image;
  const MapMetadata meta = ReadMetadata(root, yaml_path, &image);
  const Gray img = ReadMapImage(meta, yaml_path, image);
  OccupancyGrid grid = GridFromImage(img, meta);
  if (metadata != nullptr) *metadata = meta;
  return grid;
}

DistanceFieldOptions MapFieldOptions(bool allow_unknown) {
  DistanceFieldOptions options;
  options.unknown_is_occupied = !allow_unknown;
  return options;
}

void SaveMap(const OccupancyGrid& grid, const std::string& yaml_path, double occupied_thresh,
             double free_thresh) {
  Require(!grid.empty(), "{}: cannot save an empty occupancy grid", yaml_path);
  CheckThresholds(yaml_path, occupied_thresh, free_thresh);
  const fs::path yaml(yaml_path);
  const fs::path pgm = fs::path(yaml).replace_extension(".pgm");
  Require(pgm != yaml, "{}: the map YAML must not end in .pgm", yaml_path);

  // P5 image as map_saver writes it: top row first; free 254, occupied 0, anything else 205
  const int w = grid.width(), h = grid.height();
  std::string bytes =
      fmt::format("P5\n# gesture2path map, {:.3f} m/pix\n{} {}\n255\n", grid.resolution(), w, h);
  const size_t header = bytes.size();
  bytes.resize(header + size_t(w) * h);
  const double free_pct = 100.0 * free_thresh, occupied_pct = 100.0 * occupied_thresh;
  for (int row = 0; row < h; ++row) {
    const int cy = h - 1 - row;
    for (int cx = 0; cx < w; ++cx) {
      const int v = grid.at(cx, cy);
      uint8_t pixel = 205;
      if (v >= 0 && v <= free_pct) {
        pixel = 254;
      } else if (v >= occupied_pct) {
        pixel = 0;
      }
      bytes[header + size_t(row) * w + cx] = char(pixel);
    }
  }
  WriteFileAtomic(pgm.string(), bytes);

  // the YAML beside it; fmt's "{}" prints the shortest text that reads back the same double
  const Pose2& o = grid.origin();
  const std::string text = fmt::format(
      "image: \"{}\"\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: {}\n"
      "free_thresh: {}\nmode: trinary\n",
      QuoteBody(pgm.filename().string()), grid.resolution(), o.x, o.y, o.theta, occupied_thresh,
      free_thresh);
  WriteFileAtomic(yaml_path, text);
}

}  // namespace g2p::grid
