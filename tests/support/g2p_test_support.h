#pragma once
/// Helpers shared by the tests (on every test target's include path, see g2p_test).

#include <functional>
#include <string>

#include "g2p/core/error.h"

namespace g2p::test_support {

/// The message of the g2p::Error that `f` throws, or "<no error>" when it returns normally.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace g2p::test_support
