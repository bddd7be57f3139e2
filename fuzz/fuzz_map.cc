// libFuzzer target: the ROS map_server reader (YAML + PGM/PNG image) and what a loaded map feeds.
// Input: the YAML, then "\n%%\n" and the image bytes, written as map.pgm and map.png beside it
// (the YAML's `image:` picks one, or names a missing file). A map that loads must give a distance
// field (unknown lethal, as `mpc plan` reads maps) when it is small enough to compute quickly.

#include <string>

#include "fuzz_util.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/map_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace g2p;
  const auto parts = fuzz::SplitParts(data, size);
  const std::string dir = fuzz::ScratchDir();
  fuzz::WriteBytes(dir + "/map.yaml", parts[0]);
  const std::string_view image = parts.size() > 1 ? parts[1] : std::string_view();
  fuzz::WriteBytes(dir + "/map.pgm", image);
  fuzz::WriteBytes(dir + "/map.png", image);
  fuzz::ExpectOnlyProjectErrors([&] {
    grid::MapMetadata meta;
    const grid::OccupancyGrid map = grid::LoadMap(dir + "/map.yaml", &meta);
    if (int64_t(map.width()) * map.height() <= 256 * 256)
      grid::DistanceField field(map, grid::MapFieldOptions(false));
  });
  return 0;
}
