#include "g2p/core/gesture.h"

#include <algorithm>
#include <string>

#include "g2p/core/error.h"

namespace g2p {

const std::array<GestureInfo, 5>& Gestures() {
  // gesture, name, mirror, model folder, study column, collection position
  static const std::array<GestureInfo, 5> table = {{
      {Gesture::kNone, "none", "none", "", -1, 4},
      {Gesture::kCircle, "circle", "", "circle", 0, 2},
      {Gesture::kFollow, "follow", "follow", "follow", 1, 3},
      {Gesture::kLeft, "left", "right", "left_right", 2, 0},
      {Gesture::kRight, "right", "left", "left_right", 3, 1},
  }};
  return table;
}

const GestureInfo& InfoOf(Gesture g) { return Gestures()[static_cast<size_t>(g)]; }

namespace {

std::vector<Gesture> Ordered(int GestureInfo::*order) {
  std::vector<const GestureInfo*> rows;
  for (const auto& info : Gestures())
    if (info.*order >= 0) rows.push_back(&info);
  std::sort(rows.begin(), rows.end(),
            [&](const GestureInfo* a, const GestureInfo* b) { return a->*order < b->*order; });
  std::vector<Gesture> out;
  for (const auto* r : rows) out.push_back(r->gesture);
  return out;
}

}  // namespace

const std::vector<Gesture>& StudyGestures() {
  static const std::vector<Gesture> v = Ordered(&GestureInfo::study_order);
  return v;
}

const std::vector<std::string>& StudyGestureNames() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> names;
    for (Gesture g : StudyGestures()) names.emplace_back(GestureName(g));
    return names;
  }();
  return v;
}

const std::vector<Gesture>& CollectGestures() {
  static const std::vector<Gesture> v = Ordered(&GestureInfo::collect_order);
  return v;
}

std::string_view GestureName(Gesture g) { return InfoOf(g).name; }

const GestureInfo* FindGesture(std::string_view name) {
  for (const auto& info : Gestures())
    if (info.name == name) return &info;
  return nullptr;
}

Gesture ParseGesture(std::string_view name) {
  if (const GestureInfo* info = FindGesture(name)) return info->gesture;
  std::string known;
  for (const auto& info : Gestures()) known += (known.empty() ? "" : "|") + std::string(info.name);
  Fail("unknown gesture '{}' (expected {})", name, known);
}

}  // namespace g2p
