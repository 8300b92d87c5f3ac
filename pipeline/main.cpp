// gapf: aerial frames -> obstacle map -> safe UAV flight path (G-APF).
#include "gapf/common/log.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/version.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  using namespace gapf::pipeline;
  CLI::App app{"gapf: aerial frames to a safe UAV flight path (G-APF: APF-guided RRT + improved APF)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kGenerator);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  bool verbose = false;
  app.add_flag("--verbose", verbose, "Debug logs, and the libraries' own messages (OpenCV, FFmpeg, GStreamer) too");
  app.parse_complete_callback([&] {
    if (verbose && log_level == "info") log_level = "debug";
    gapf::log::setLevel(gapf::log::parseLevel(log_level));
    configureLibraryLogs(log_level == "debug" || log_level == "trace");
  });

  CommandContext ctx;
  addPlanCommand(app, ctx);
  addExportCommand(app, ctx);
  addPlotCommand(app, ctx);
  addDetectCommand(app, ctx);
  addRunCommand(app, ctx);
  addTelemetryCommand(app, ctx);

  // The one place where exceptions become exit codes (README "Exit codes"); subcommands throw.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (app.get_subcommands().empty() && dynamic_cast<const CLI::RequiredError*>(&e)) {
      std::cerr << app.help();  // `gapf` alone: the usage, and exit 2
      return 2;
    }
    return app.exit(e) == 0 ? 0 : 2;
  } catch (...) {
    return exitCodeOfCurrentException(std::cerr);
  }
  return ctx.exit_code;
}
