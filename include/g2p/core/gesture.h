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
#include <string>
#include <string_view>
#include <vector>

namespace g2p {

enum class Gesture { kNone = 0, kCircle, kFollow, kLeft, kRight };

struct GestureInfo {
  Gesture gesture;
  std::string_view name;     // in configs, datasets, trial JSON and reports
  // what the gesture's answer becomes in a mirrored room: another gesture (left <-> right: the
  // mirror augmentation adds those windows), itself, or "" (a clockwise circle answers nothing)
  std::string_view mirror;
  std::string_view model;    // the per-gesture Gesture2Path model folder answering it ("": none)
  int study_order;           // column in the study's tables and trial plan (-1: not studied)
  int collect_order;         // position in the collection's interleaved plan
};

/// One row per gesture, in enum order.
const std::array<GestureInfo, 5>& Gestures();
const GestureInfo& InfoOf(Gesture g);
/// The studied gestures in study order (circle, follow, left, right).
const std::vector<Gesture>& StudyGestures();
/// Their names, in the same order.
const std::vector<std::string>& StudyGestureNames();
/// Every gesture in collection order (left, right, circle, follow, none).
const std::vector<Gesture>& CollectGestures();

/// The row of a gesture name; null when `name` is not one.
const GestureInfo* FindGesture(std::string_view name);

/// "none" | "circle" | "follow" | "left" | "right".
std::string_view GestureName(Gesture g);
/// Inverse of GestureName; throws g2p::Error "unknown gesture 'x' (expected none|circle|...)".
Gesture ParseGesture(std::string_view name);

}  // namespace g2p
