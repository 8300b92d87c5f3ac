#pragma once
// Subcommands of the gapf executable. Each lives in its own pipeline/src/cmd_<name>.cpp and is
// registered in pipeline/main.cpp.
//
// Exit codes (documented in README.md):
//   0  success
//   1  the job ran but did not fully succeed (e.g. no path to the goal: the partial path is
//      written and marked partial)
//   2  bad input or usage (missing/invalid file, bad field, start inside an obstacle, ...)
//   3  unexpected internal error
//   4  an output could not be written because of the device (disk full, quota, I/O error)
//   130 / 143  gapf run stopped by SIGINT / SIGTERM (the current sequence abandoned; rerun resumes)
#include "gapf/common/input_error.hpp"

#include <CLI/CLI.hpp>

#include <iosfwd>

#include <stdexcept>
#include <string>

namespace gapf::pipeline {

// Anything the user can fix throws gapf::InputError; main() alone turns exceptions into exit codes.

struct CommandContext {
  int exit_code = 0;
};

// The one mapping from exceptions to the exit codes above, for main()'s catch (...): rethrows the
// exception in flight, prints its message to `err` and returns its code (Interrupted 128 + signal,
// InputError 2, OutputError 2 or 4, anything else 3 "internal error").
int exitCodeOfCurrentException(std::ostream& err);

void addPlanCommand(CLI::App& app, CommandContext& ctx);
void addExportCommand(CLI::App& app, CommandContext& ctx);
void addPlotCommand(CLI::App& app, CommandContext& ctx);
void addDetectCommand(CLI::App& app, CommandContext& ctx);
void addRunCommand(CLI::App& app, CommandContext& ctx);
void addTelemetryCommand(CLI::App& app, CommandContext& ctx);

}  // namespace gapf::pipeline
