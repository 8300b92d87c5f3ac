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

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gapf::pipeline {

// Anything the user can fix throws gapf::InputError; main() alone turns exceptions into exit codes.

struct CommandContext {
  int exit_code = 0;
};

// The one mapping from exceptions to the exit codes above, for main()'s catch (...): rethrows the
// exception in flight, prints its message to `err` and returns its code (Interrupted 128 + signal,
// InputError 2, OutputError 2 or 4, anything else 3 "internal error").
int exitCodeOfCurrentException(std::ostream& err);

// A message made safe for a terminal: valid UTF-8 kept, control bytes (ESC, CR, ...) and bytes
// that are not UTF-8 written as \xNN, and cut after `max_bytes` with "...". Every error main()
// prints goes through it, so a reader that quotes a garbage file's bytes never sends them raw.
std::string terminalSafe(std::string_view message, std::size_t max_bytes = 2000);

// Third-party libraries' own terminal output (OpenCV's [ WARN ] / [ERROR] log lines, FFmpeg's
// and GStreamer's messages through OpenCV's videoio) stays off the terminal unless `verbose`
// (--log-level debug or trace): gapf reports what failed in its own words.
void configureLibraryLogs(bool verbose);

void addPlanCommand(CLI::App& app, CommandContext& ctx);
void addExportCommand(CLI::App& app, CommandContext& ctx);
void addPlotCommand(CLI::App& app, CommandContext& ctx);
void addDetectCommand(CLI::App& app, CommandContext& ctx);
void addRunCommand(CLI::App& app, CommandContext& ctx);
void addTelemetryCommand(CLI::App& app, CommandContext& ctx);

}  // namespace gapf::pipeline
