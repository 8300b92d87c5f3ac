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
#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>

namespace gapf::pipeline {

// Thrown for anything the user can fix; main() prints the message and exits with 2.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CommandContext {
  int exit_code = 0;
};

void addPlanCommand(CLI::App& app, CommandContext& ctx);
void addExportCommand(CLI::App& app, CommandContext& ctx);
void addPlotCommand(CLI::App& app, CommandContext& ctx);
void addDetectCommand(CLI::App& app, CommandContext& ctx);
void addRunCommand(CLI::App& app, CommandContext& ctx);
void addTelemetryCommand(CLI::App& app, CommandContext& ctx);

}  // namespace gapf::pipeline
