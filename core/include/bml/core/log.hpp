#pragma once
// Logging: spdlog to stderr with one configurable level for the whole process.
#include <spdlog/spdlog.h>

#include <string_view>

namespace bml::log {

// Sets up the stderr logger; level is one of trace, debug, info, warn, error, off.
// Throws InputError for an unknown level name.
void setup(std::string_view level);

}  // namespace bml::log
