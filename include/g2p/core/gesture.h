#pragma once
/// The gestures of the study (paper section IV-A), shared by the simulator (which animates them),
/// the judges (which score the answers) and everything downstream. `none` is a scenario without a
/// gesture. The enumerator values are fixed: the study derives trial seeds from them.

#include <string_view>

namespace g2p {

enum class Gesture { kNone = 0, kCircle, kFollow, kLeft, kRight };

/// "none" | "circle" | "follow" | "left" | "right".
std::string_view GestureName(Gesture g);
/// Inverse of GestureName; throws g2p::Error "unknown gesture 'x' (expected none|circle|...)".
Gesture ParseGesture(std::string_view name);

}  // namespace g2p
