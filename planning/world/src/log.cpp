#include "gapf/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <stdexcept>

namespace gapf::log {
namespace {

std::atomic<Level> g_level{Level::Info};

spdlog::logger& logger() {
  // Logs go to stderr so that stdout stays free for machine-readable output.
  static auto instance = [] {
    auto l = spdlog::stderr_color_mt("gapf");
    l->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    l->set_level(spdlog::level::trace);  // filtering happens in the facade
    return l;
  }();
  return *instance;
}

spdlog::level::level_enum toSpd(Level l) {
  switch (l) {
    case Level::Trace: return spdlog::level::trace;
    case Level::Debug: return spdlog::level::debug;
    case Level::Info: return spdlog::level::info;
    case Level::Warn: return spdlog::level::warn;
    case Level::Error: return spdlog::level::err;
    case Level::Off: return spdlog::level::off;
  }
  return spdlog::level::info;
}

}  // namespace

void setLevel(Level l) { g_level.store(l); }
Level level() { return g_level.load(std::memory_order_relaxed); }

Level parseLevel(std::string_view name) {
  if (name == "trace") return Level::Trace;
  if (name == "debug") return Level::Debug;
  if (name == "info") return Level::Info;
  if (name == "warn") return Level::Warn;
  if (name == "error") return Level::Error;
  if (name == "off") return Level::Off;
  throw std::invalid_argument("unknown log level '" + std::string(name) +
                              "' (expected trace|debug|info|warn|error|off)");
}

void write(Level l, std::string_view message) {
  if (l < level() || l == Level::Off) return;
  logger().log(toSpd(l), "{}", message);
}

}  // namespace gapf::log
