#pragma once
// The one logging facade of gapf. Every module logs through these functions so that the sink,
// the level and the format are decided in one place (spdlog underneath). Keep hot loops silent:
// log per stage or per frame, never per iteration.
#include <spdlog/fmt/fmt.h>

#include <string>
#include <string_view>
#include <utility>

namespace gapf::log {

enum class Level { Trace, Debug, Info, Warn, Error, Off };

void setLevel(Level level);
Level level();
// Parses "trace|debug|info|warn|error|off"; throws std::invalid_argument otherwise.
Level parseLevel(std::string_view name);

void write(Level level, std::string_view message);

template <typename... Args>
void debug(fmt::format_string<Args...> f, Args&&... args) {
  if (level() <= Level::Debug) write(Level::Debug, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... args) {
  if (level() <= Level::Info) write(Level::Info, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... args) {
  if (level() <= Level::Warn) write(Level::Warn, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void error(fmt::format_string<Args...> f, Args&&... args) {
  if (level() <= Level::Error) write(Level::Error, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace gapf::log
