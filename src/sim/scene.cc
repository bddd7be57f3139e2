#include "g2p/sim/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/grid/map_io.h"
#include "g2p/sim/person.h"
#include "geometry.h"

namespace g2p::sim {

namespace {

constexpr double kPi = std::numbers::pi;

// occupied map cells merged into rectangles: row runs, then equal runs stacked over rows
void MapRectangles(const grid::OccupancyGrid& g, int threshold, SceneLayout* layout,
                   double wall_height) {
  struct Run {
    int x0, x1, y0, y1;
  };
  std::vector<Run> open, done;
  for (int cy = 0; cy < g.height(); ++cy) {
    std::vector<Run> row;
    for (int cx = 0; cx < g.width();) {
      if (g.at(cx, cy) < threshold) {
        ++cx;
        continue;
      }
      int e = cx;
      while (e + 1 < g.width() && g.at(e + 1, cy) >= threshold) ++e;
      row.push_back({cx, e, cy, cy});
      cx = e + 1;
    }
    std::vector<Run> next;
    for (Run r : row) {
      auto it = std::find_if(open.begin(), open.end(),
                             [&](const Run& o) { return o.x0 == r.x0 && o.x1 == r.x1; });
      if (it != open.end()) {
        r.y0 = it->y0;
        open.erase(it);
      }
      next.push_back(r);
    }
    for (const Run& o : open) done.push_back(o);
    open = std::move(next);
  }
  for (const Run& o : open) done.push_back(o);
  const double res = g.resolution();
  int i = 0;
  for (const Run& r : done) {
    StaticObstacle o;
    o.kind = StaticObstacle::Kind::kBox;
    o.name = fmt::format("map_{}", i++);
    const Eigen::Vector2d lo(r.x0 * res, r.y0 * res), hi((r.x1 + 1) * res, (r.y1 + 1) * res);
    o.centre = g.origin().TransformPoint(0.5 * (lo + hi));
    o.half_x = 0.5 * (hi.x() - lo.x());
    o.half_y = 0.5 * (hi.y() - lo.y());
    o.yaw = g.origin().theta;
    o.height = wall_height;
    layout->obstacles.push_back(o);
  }
}

std::string Rgb(const std::array<double, 3>& c, double a = 1.0) {
  return fmt::format("{:.3f} {:.3f} {:.3f} {:.3f}", c[0], c[1], c[2], a);
}

}  // namespace

SceneLayout MakeLayout(const RoomConfig& room) {
  room.Validate();
  SceneLayout L;
  L.wall_height = room.wall_height;
  if (!room.map_yaml.empty()) {
    // walls extruded from a map_server map
    const grid::OccupancyGrid map = grid::LoadMap(room.map_yaml);
    const double w = map.width() * map.resolution(), h = map.height() * map.resolution();
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Eigen::Vector2d& g : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                     Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
      const Eigen::Vector2d p = map.origin().TransformPoint(g);
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
    L.x_min = x0, L.x_max = x1, L.y_min = y0, L.y_max = y1;
    MapRectangles(map, room.map_occupied_threshold, &L, room.wall_height);
    Require(!L.obstacles.empty(), "room.map_yaml '{}' has no occupied cells (>= {})",
            room.map_yaml, room.map_occupied_threshold);
  } else {
    // four walls standing just outside the floor rectangle
    const double hw = 0.5 * room.width, hd = 0.5 * room.depth, t = room.wall_thickness;
    L.x_min = -hw, L.x_max = hw, L.y_min = -hd, L.y_max = hd;
    auto wall = [&](const char* name, double cx, double cy, double hx, double hy) {
      StaticObstacle o;
      o.name = name;
      o.centre = {cx, cy};
      o.half_x = hx;
      o.half_y = hy;
      o.height = room.wall_height;
      L.obstacles.push_back(o);
    };
    wall("wall_east", hw + t / 2, 0, t / 2, hd + t);
    wall("wall_west", -hw - t / 2, 0, t / 2, hd + t);
    wall("wall_north", 0, hd + t / 2, hw + t, t / 2);
    wall("wall_south", 0, -hd - t / 2, hw + t, t / 2);
  }
  int i = 0;
  for (const PillarConfig& p : room.pillars) {
    StaticObstacle o;
    o.kind = StaticObstacle::Kind::kCircle;
    o.name = fmt::format("pillar_{}", i++);
    o.centre = {p.x, p.y};
    o.radius = p.radius;
    o.height = p.height;
    L.obstacles.push_back(o);
  }
  i = 0;
  for (const TableConfig& t : room.tables) {
    StaticObstacle o;
    o.name = fmt::format("table_{}", i++);
    o.centre = {t.x, t.y};
    o.half_x = t.length / 2;
    o.half_y = t.width / 2;
    o.yaw = t.yaw_deg * kPi / 180.0;
    o.height = t.height;
    L.obstacles.push_back(o);
  }
  return L;
}

double PointClearance(const SceneLayout& layout, const Eigen::Vector2d& p, int* nearest) {
  double best = 1e300;
  int arg = -1;
  for (size_t i = 0; i < layout.obstacles.size(); ++i) {
    const StaticObstacle& o = layout.obstacles[i];
    double d;
    if (o.kind == StaticObstacle::Kind::kCircle) {
      d = std::max(0.0, (p - o.centre).norm() - o.radius);
    } else {
      d = geom2::Rect{o.centre, o.half_x, o.half_y, o.yaw}.PointDistance(p);
    }
    if (d < best) best = d, arg = static_cast<int>(i);
  }
  if (nearest) *nearest = arg;
  return best;
}

namespace {

// the model header: options, visual quality, assets, lights and the floor (opens <worldbody>)
void AppendHeaderXml(const SimConfig& cfg, const RoomConfig& room, const SceneLayout& L,
                     std::string* out) {
  std::string& x = *out;
  const int res = std::max(cfg.camera.resolution, 8);
  const double extent = std::max(L.x_max - L.x_min, L.y_max - L.y_min);
  x += fmt::format(R"(<mujoco model="g2p_study_room">
  <compiler angle="radian"/>
  <option timestep="{dt}"/>
  <statistic extent="{ext:.3f}" center="{cx:.3f} {cy:.3f} 1"/>
  <visual>
    <global offwidth="{res}" offheight="{res}"/>
    <quality shadowsize="{shadow}" offsamples="{ms}" numslices="{nsl}" numstacks="{nst}"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="{hl:.3f} {hl:.3f} {hl:.3f}" specular="0.05 0.05 0.05"/>
    <map znear="{znear:.5f}" zfar="{zfar:.3f}"/>
  </visual>
  <asset>
{sky}    <texture name="floor_tex" type="2d" builtin="checker" rgb1="{f1}" rgb2="{f2}" width="64" height="64"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="{rep:.4f} {rep:.4f}" texuniform="true"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 8" dir="0.3 0.2 -1" diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1" castshadow="{cast}"/>
    <light name="fill" directional="true" pos="0 0 8" dir="-0.4 -0.3 -1" diffuse="0.20 0.20 0.20" specular="0 0 0" castshadow="false"/>
    <geom name="floor" type="plane" group="{gf}" pos="{cx:.3f} {cy:.3f} 0" size="{fx:.3f} {fy:.3f} 0.1" material="floor_mat" contype="0" conaffinity="0"/>
)",
                   fmt::arg("dt", cfg.dt()), fmt::arg("ext", extent),
                   fmt::arg("cx", 0.5 * (L.x_min + L.x_max)),
                   fmt::arg("cy", 0.5 * (L.y_min + L.y_max)), fmt::arg("res", res),
                   fmt::arg("shadow", cfg.render.shadows ? 2048 : 0),
                   fmt::arg("ms", cfg.render.multisamples),
                   fmt::arg("nsl", cfg.render.numslices), fmt::arg("nst", cfg.render.numstacks),
                   fmt::arg("sky", cfg.render.skybox
                                       ? "    <texture name=\"sky\" type=\"skybox\" "
                                         "builtin=\"gradient\" rgb1=\"0.93 0.94 0.96\" "
                                         "rgb2=\"0.70 0.74 0.80\" width=\"32\" "
                                         "height=\"32\"/>\n"
                                       : ""), fmt::arg("hl", cfg.render.headlight),
                   fmt::arg("znear", 0.02 / extent), fmt::arg("zfar", 60.0 / extent),
                   fmt::arg("f1", fmt::format("{:.3f} {:.3f} {:.3f}", room.floor_rgb1[0],
                                              room.floor_rgb1[1], room.floor_rgb1[2])),
                   fmt::arg("f2", fmt::format("{:.3f} {:.3f} {:.3f}", room.floor_rgb2[0],
                                              room.floor_rgb2[1], room.floor_rgb2[2])),
                   fmt::arg("rep", 0.5 / room.floor_tile),
                   fmt::arg("cast", cfg.render.shadows ? "true" : "false"),
                   fmt::arg("gf", kGroupFloor),
                   fmt::arg("fx", 0.5 * (L.x_max - L.x_min) + 1.0),
                   fmt::arg("fy", 0.5 * (L.y_max - L.y_min) + 1.0));
}

// the static scene: walls (and map blocks), pillars, tables
void AppendStaticXml(const RoomConfig& room, const SceneLayout& L, std::string* out) {
  std::string& x = *out;
  for (const StaticObstacle& o : L.obstacles) {
    if (o.name.rfind("table_", 0) == 0) continue;
    if (o.kind == StaticObstacle::Kind::kCircle) {
      x += fmt::format(
          "    <geom name=\"{}\" type=\"cylinder\" group=\"{}\" pos=\"{:.4f} {:.4f} {:.4f}\" "
          "size=\"{:.4f} {:.4f}\" rgba=\"0.72 0.70 0.66 1\" contype=\"0\" conaffinity=\"0\"/>\n",
          o.name, kGroupStatic, o.centre.x(), o.centre.y(), o.height / 2, o.radius, o.height / 2);
    } else {
      x += fmt::format(
          "    <geom name=\"{}\" type=\"box\" group=\"{}\" pos=\"{:.4f} {:.4f} {:.4f}\" "
          "euler=\"0 0 {:.6f}\" size=\"{:.4f} {:.4f} {:.4f}\" rgba=\"{}\" contype=\"0\" "
          "conaffinity=\"0\"/>\n",
          o.name, kGroupStatic, o.centre.x(), o.centre.y(), o.height / 2, o.yaw, o.half_x,
          o.half_y, o.height / 2, Rgb(room.wall_rgb));
    }
  }
  for (size_t i = 0; i < room.tables.size(); ++i) {
    const TableConfig& t = room.tables[i];
    x += fmt::format("    <body name=\"table_{}\" pos=\"{:.4f} {:.4f} 0\" euler=\"0 0 {:.6f}\">\n",
                     i, t.x, t.y, t.yaw_deg * kPi / 180.0);
    x += fmt::format(
        "      <geom type=\"box\" group=\"{}\" pos=\"0 0 {:.4f}\" size=\"{:.4f} {:.4f} 0.02\" "
        "rgba=\"0.55 0.38 0.22 1\" contype=\"0\" conaffinity=\"0\"/>\n",
        kGroupStatic, t.height - 0.02, t.length / 2, t.width / 2);
    for (int k = 0; k < 4; ++k) {
      const double lx = (k & 1 ? 1 : -1) * (t.length / 2 - 0.05);
      const double ly = (k & 2 ? 1 : -1) * (t.width / 2 - 0.05);
      x += fmt::format(
          "      <geom type=\"cylinder\" group=\"{}\" pos=\"{:.4f} {:.4f} {:.4f}\" "
          "size=\"0.03 {:.4f}\" rgba=\"0.3 0.3 0.3 1\" contype=\"0\" conaffinity=\"0\"/>\n",
          kGroupStatic, lx, ly, (t.height - 0.04) / 2, (t.height - 0.04) / 2);
    }
    x += "    </body>\n";
  }
}

// the robot: rectangular base, mast and head with the camera looking along robot +x
void AppendRobotXml(const SimConfig& cfg, std::string* out) {
  std::string& x = *out;
  const CameraConfig& cam = cfg.camera;
  const RobotConfig& rb = cfg.robot;
  const double tilt = cam.tilt_deg * kPi / 180.0;
  const double head_z = cam.height;
  x += fmt::format(R"(    <body name="robot" mocap="true" pos="0 0 0">
      <geom name="robot_base" type="box" group="{g}" pos="{bx:.4f} 0 {bz:.4f}" size="{hx:.4f} {hy:.4f} {bh:.4f}" rgba="{rgb}" contype="0" conaffinity="0"/>
      <geom name="robot_bumper" type="box" group="{g}" pos="{fx:.4f} 0 {bz:.4f}" size="0.02 {hy2:.4f} {bh2:.4f}" rgba="0.9 0.6 0.1 1" contype="0" conaffinity="0"/>
      <geom name="robot_mast" type="box" group="{g}" pos="-0.05 0 {mz:.4f}" size="0.04 0.04 {mh:.4f}" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
      <geom name="robot_head" type="box" group="{g}" pos="{hdx:.4f} 0 {hz:.4f}" size="0.07 0.1 0.06" rgba="0.85 0.85 0.88 1" contype="0" conaffinity="0"/>
      <camera name="head_camera" pos="{cfx:.4f} 0 {hz:.4f}" xyaxes="0 -1 0 {ux:.6f} 0 {uz:.6f}" fovy="{fovy:.4f}"/>
    </body>
)",
                   fmt::arg("g", kGroupRobot), fmt::arg("bx", rb.x_offset),
                   fmt::arg("bz", 0.03 + rb.base_height / 2),
                   fmt::arg("hx", rb.length / 2), fmt::arg("hy", rb.width / 2),
                   fmt::arg("bh", rb.base_height / 2), fmt::arg("rgb", Rgb(rb.rgb)),
                   fmt::arg("fx", rb.x_offset + rb.length / 2), fmt::arg("hy2", rb.width / 2 - 0.02),
                   fmt::arg("bh2", rb.base_height / 4),
                   fmt::arg("mz", 0.03 + rb.base_height + (head_z - rb.base_height - 0.09) / 2),
                   fmt::arg("mh", std::max(0.01, (head_z - rb.base_height - 0.09) / 2)),
                   fmt::arg("hdx", cam.forward - 0.075), fmt::arg("hz", head_z),
                   fmt::arg("cfx", cam.forward), fmt::arg("ux", -std::sin(tilt)),
                   fmt::arg("uz", std::cos(tilt)), fmt::arg("fovy", cam.fovy_deg));
}

// a person: one mocap body per segment; sizes and colours are set from the style at Reset.
// Bodies are named <body_prefix><segment>, geoms <geom_prefix><segment>_<k> (PersonNames).
void AppendPersonXml(const std::string& body_prefix, const std::string& geom_prefix,
                     std::string* out) {
  std::string& x = *out;
  auto geom = [&](const char* type, int seg, int k, const char* extra = "") {
    return fmt::format(
        "      <geom name=\"{}{}_{}\" type=\"{}\" group=\"{}\" size=\"0.05 0.05 0.05\" "
        "rgba=\"0.5 0.5 0.5 1\" contype=\"0\" conaffinity=\"0\" {}/>\n",
        geom_prefix, SegmentName(seg), k, type, kGroupPerson, extra);
  };
  for (int s = 0; s < kNumSegments; ++s) {
    x += fmt::format("    <body name=\"{}{}\" mocap=\"true\" pos=\"0 0 {}\">\n", body_prefix,
                     SegmentName(s), -10 - s);
    switch (s) {
      case kSegPelvis:
        x += geom("ellipsoid", s, 0);
        break;
      case kSegTorso:
        x += geom("ellipsoid", s, 0);
        x += geom("capsule", s, 1, "zaxis=\"0 1 0\"");
        x += geom("capsule", s, 2);
        x += geom("ellipsoid", s, 3);
        break;
      case kSegHead:
        x += geom("sphere", s, 0);
        x += geom("ellipsoid", s, 1);
        x += geom("sphere", s, 2);
        break;
      case kSegLeftFoot:
      case kSegRightFoot:
        x += geom("box", s, 0);
        break;
      default:
        x += geom("capsule", s, 0);
        break;
    }
    x += "    </body>\n";
  }
}

}  // namespace

PersonNames PersonNamesOf(int person) {
  if (person == 0) return {"p_", "pg_"};
  return {fmt::format("b{}_", person - 1), fmt::format("bg{}_", person - 1)};
}

std::string BuildSceneXml(const SimConfig& cfg, const RoomConfig& room, const SceneLayout& L,
                          int bystanders) {
  Require(bystanders >= 0 && bystanders <= kMaxBystanders,
          "the scene holds 0 to {} bystanders, got {}", kMaxBystanders, bystanders);
  std::string x;
  x.reserve(16384);
  AppendHeaderXml(cfg, room, L, &x);
  AppendStaticXml(room, L, &x);
  AppendRobotXml(cfg, &x);
  for (int i = 0; i <= bystanders; ++i) {
    const PersonNames names = PersonNamesOf(i);
    AppendPersonXml(names.body_prefix, names.geom_prefix, &x);
  }
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

}  // namespace g2p::sim
