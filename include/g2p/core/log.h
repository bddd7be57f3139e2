#pragma once
/// Logging through spdlog: `g2p::log::info("wrote {}", path)` etc. Messages go to stderr.

#include <spdlog/spdlog.h>

#include <string>

namespace g2p::log {

using spdlog::debug;
using spdlog::error;
using spdlog::info;
using spdlog::warn;

/// Sets the level by name ("trace", "debug", "info", "warn", "error", "off"); throws g2p::Error
/// on an unknown name. Installs the project's stderr pattern the first time.
void Init(const std::string& level = "info");

}  // namespace g2p::log
