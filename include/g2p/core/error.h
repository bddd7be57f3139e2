#pragma once
/// Errors for bad input and configuration. Messages name the file or field and what was expected.
/// Runtime outcomes inside control loops are statuses, never exceptions.

#include <stdexcept>
#include <string>

#include <fmt/core.h>

namespace g2p {

/// Bad input: a malformed file, an unknown or invalid config key, wrong sizes.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws g2p::Error with a fmt-formatted message.
template <class... Args>
[[noreturn]] void Fail(fmt::format_string<Args...> f, Args&&... args) {
  throw Error(fmt::format(f, std::forward<Args>(args)...));
}

/// Throws g2p::Error naming `field` when `ok` is false.
template <class... Args>
void Require(bool ok, fmt::format_string<Args...> f, Args&&... args) {
  if (!ok) throw Error(fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace g2p
