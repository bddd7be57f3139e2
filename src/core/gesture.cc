#include "g2p/core/gesture.h"

#include <algorithm>
#include <fmt/format.h>
#include <string>

#include "g2p/core/error.h"

namespace g2p {

const std::array<GestureInfo, kGestureCount>& Gestures() {
  // gesture, name, mirror, model folder, study column, collection position, in the paper
  // none's model: a per-gesture family meets a person who does not gesture with its left/right
  // network (the one that must read a side from the arms; with no arm out it should pass plainly)
  static const std::array<GestureInfo, kGestureCount> table = {{
      {Gesture::kNone, "none", "none", "left_right", 4, 4, false},
      {Gesture::kCircle, "circle", "", "circle", 0, 2, true},
      {Gesture::kFollow, "follow", "follow", "follow", 1, 3, true},
      {Gesture::kLeft, "left", "right", "left_right", 2, 0, true},
      {Gesture::kRight, "right", "left", "left_right", 3, 1, true},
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

std::vector<std::string> NamesOf(const std::vector<Gesture>& gestures) {
  std::vector<std::string> names;
  for (Gesture g : gestures) names.emplace_back(GestureName(g));
  return names;
}

}  // namespace

const std::vector<Gesture>& StudyGestures() {
  static const std::vector<Gesture> v = Ordered(&GestureInfo::study_order);
  return v;
}

const std::vector<std::string>& StudyGestureNames() {
  static const std::vector<std::string> v = NamesOf(StudyGestures());
  return v;
}

const std::vector<Gesture>& PaperGestures() {
  static const std::vector<Gesture> v = [] {
    std::vector<Gesture> out;
    for (Gesture g : StudyGestures())
      if (InfoOf(g).in_paper) out.push_back(g);
    return out;
  }();
  return v;
}

const std::vector<std::string>& PaperGestureNames() {
  static const std::vector<std::string> v = NamesOf(PaperGestures());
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

GestureCounts::GestureCounts(Order order, const char* noun,
                             std::initializer_list<std::pair<Gesture, int>> defaults,
                             int min_total)
    : order_(order), min_total_(min_total) {
  for (const auto& [g, n] : defaults) (*this)[g] = n;
  for (const auto& info : Gestures())
    docs_[static_cast<size_t>(info.gesture)] =
        info.gesture == Gesture::kNone ? fmt::format("{} without a gesture", noun)
                                       : fmt::format("{} of the {} gesture", noun, info.name);
}

int GestureCounts::total() const {
  int sum = 0;
  for (Gesture g : gestures()) sum += (*this)[g];
  return sum;
}

const std::vector<Gesture>& GestureCounts::gestures() const {
  return order_ == Order::kStudy ? StudyGestures() : CollectGestures();
}

void GestureCounts::Validate() const {
  for (Gesture g : gestures())
    Require((*this)[g] >= 0, "counts must be >= 0, got {}: {}", GestureName(g), (*this)[g]);
  Require(total() >= min_total_, "counts: {} in all, at least {} needed", total(), min_total_);
}

Gesture ParseGesture(std::string_view name) {
  if (const GestureInfo* info = FindGesture(name)) return info->gesture;
  std::string known;
  for (const auto& info : Gestures()) {
    if (!known.empty()) known += '|';
    known += info.name;
  }
  Fail("unknown gesture '{}' (expected {})", name, known);
}

}  // namespace g2p
