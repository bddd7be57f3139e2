#include "g2p/core/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "g2p/core/error.h"

namespace g2p::log {

void Init(const std::string& level) {
  static bool installed = false;
  if (!installed) {
    auto logger = spdlog::stderr_color_mt("g2p");
    logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    spdlog::set_default_logger(logger);
    installed = true;
  }
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off")
    Fail("unknown log level '{}' (expected trace, debug, info, warn, error or off)", level);
  spdlog::set_level(lvl);
}

}  // namespace g2p::log
