#include "bml/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "bml/core/error.hpp"

namespace bml::log {

void setup(std::string_view level) {
  const auto lvl = spdlog::level::from_str(std::string(level));
  if (lvl == spdlog::level::off && level != "off")
    throw InputError("--log-level: unknown level '" + std::string(level) +
                     "' (trace, debug, info, warn, error, off)");
  auto logger = spdlog::stderr_color_mt("bmlicap");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
}

}  // namespace bml::log
