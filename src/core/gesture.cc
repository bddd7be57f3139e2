#include "g2p/core/gesture.h"

#include "g2p/core/error.h"

namespace g2p {

std::string_view GestureName(Gesture g) {
  switch (g) {
    case Gesture::kNone: return "none";
    case Gesture::kCircle: return "circle";
    case Gesture::kFollow: return "follow";
    case Gesture::kLeft: return "left";
    case Gesture::kRight: return "right";
  }
  return "?";
}

Gesture ParseGesture(std::string_view name) {
  for (Gesture g : {Gesture::kNone, Gesture::kCircle, Gesture::kFollow, Gesture::kLeft,
                    Gesture::kRight})
    if (GestureName(g) == name) return g;
  Fail("unknown gesture '{}' (expected none|circle|follow|left|right)", name);
}

}  // namespace g2p
