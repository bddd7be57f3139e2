#pragma once
/// The gestures of the study (paper section IV-A), shared by the simulator (which animates them),
/// the judges (which score the answers) and everything downstream. `none` is a scenario without a
/// gesture. The enumerator values are fixed: the study derives trial seeds from them.
///
/// The gesture table (Gestures()) holds every fact about a gesture that is not behaviour: its
/// name, its mirror image, the per-gesture model folder that answers it, and where it sits in the
/// study's tables and the collection's plan. Behaviour (the person's motion, the expert's answer,
/// the judge's rule) is a switch over Gesture without `default:` in sim, expert and judge, so
/// -Wswitch names every place a new gesture must be taught.

#include <array>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <utility>
#include <string_view>
#include <vector>

namespace g2p {

enum class Gesture { kNone = 0, kCircle, kFollow, kLeft, kRight };
inline constexpr size_t kGestureCount = 5;  // enumerators, rows of the table

struct GestureInfo {
  Gesture gesture;
  std::string_view name;     // in configs, datasets, trial JSON and reports
  // what the gesture's answer becomes in a mirrored room: another gesture (left <-> right: the
  // mirror augmentation adds those windows), itself, or "" (a clockwise circle answers nothing)
  std::string_view mirror;
  std::string_view model;    // the per-gesture Gesture2Path model folder answering it ("": none)
  int study_order;           // column in the study's tables and trial plan (-1: not studied)
  int collect_order;         // position in the collection's interleaved plan
  bool in_paper;             // one of the paper's four gestures (its tables and statistics)
};

/// One row per gesture, in enum order.
const std::array<GestureInfo, kGestureCount>& Gestures();
const GestureInfo& InfoOf(Gesture g);
/// The studied cases in study order (circle, follow, left, right, none).
const std::vector<Gesture>& StudyGestures();
/// Their names, in the same order.
const std::vector<std::string>& StudyGestureNames();
/// The paper's four gestures in study order (circle, follow, left, right): its Table I, Fig. 7-8
/// and the ANOVA compare these; `none` is ours.
const std::vector<Gesture>& PaperGestures();
const std::vector<std::string>& PaperGestureNames();
/// Every gesture in collection order (left, right, circle, follow, none).
const std::vector<Gesture>& CollectGestures();

/// The row of a gesture name; null when `name` is not one.
const GestureInfo* FindGesture(std::string_view name);

/// A count per gesture (trials, demonstrations) as one config block with a key per gesture:
/// `counts: {left: 150, right: 150, circle: 60, follow: 120, none: 0}`. The keys are the table's
/// names in the table's study order (studied gestures only) or collection order (all), so a new
/// gesture's row gives it its key.
class GestureCounts {
 public:
  enum class Order { kStudy, kCollect };
  /// `noun` names the counted things in the key docs ("trials of the left gesture"); gestures not
  /// in `defaults` start at 0; Validate() requires every count >= 0 and their sum >= min_total.
  GestureCounts(Order order, const char* noun,
                std::initializer_list<std::pair<Gesture, int>> defaults, int min_total = 0);

  int operator[](Gesture g) const { return n_[static_cast<size_t>(g)]; }
  int& operator[](Gesture g) { return n_[static_cast<size_t>(g)]; }
  int total() const;
  /// The gestures that have a key, in key order.
  const std::vector<Gesture>& gestures() const;

  template <class V>
  void Visit(V& v) {
    for (Gesture g : gestures()) {
      const size_t i = static_cast<size_t>(g);
      v(InfoOf(g).name.data(), n_[i], docs_[i].c_str());
    }
  }
  void Validate() const;

 private:
  Order order_;
  int min_total_;
  std::array<int, kGestureCount> n_{};
  std::array<std::string, kGestureCount> docs_;
};

/// "none" | "circle" | "follow" | "left" | "right".
std::string_view GestureName(Gesture g);
/// Inverse of GestureName; throws g2p::Error "unknown gesture 'x' (expected none|circle|...)".
Gesture ParseGesture(std::string_view name);

}  // namespace g2p
