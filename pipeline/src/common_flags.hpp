#pragma once
// The flags every command takes, each with one help text: --quiet (gapf run, detect, plan,
// export, plot, telemetry) and --no-timings (the commands whose output holds timings: run, plan).
#include "gapf/common/log.hpp"

#include <CLI/CLI.hpp>

#include <string>

namespace gapf::pipeline {

inline void addQuietFlag(CLI::App& sub, bool& quiet) {
  sub.add_flag("--quiet", quiet, "No progress, no summary and no info logs (warnings and errors only)");
}

// `what`: where the seconds would go ("path.json").
inline void addNoTimingsFlag(CLI::App& sub, bool& timings, const std::string& what) {
  sub.add_flag("!--no-timings", timings, "Leave seconds out of " + what + ", so that reruns are byte-identical");
}

// --quiet: warnings and errors stay; a lower --log-level given with it is raised to warn.
inline void applyQuiet(bool quiet) {
  if (quiet && log::level() < log::Level::Warn) log::setLevel(log::Level::Warn);
}

}  // namespace gapf::pipeline
