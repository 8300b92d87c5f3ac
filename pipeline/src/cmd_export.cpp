// gapf export: path.json -> a mission-tool, GIS or viewer file (pipeline/README-export.md).
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "cli_checks.hpp"
#include "cli_params.hpp"
#include "common_flags.hpp"

#include <cstdio>
#include <memory>
#include <optional>

namespace gapf::pipeline {
namespace {

struct ExportOptions {
  std::string path;
  std::string raw_path;
  std::string format;
  std::string home;
  std::string out;
  std::string firmware = "px4";
  // ExportConfig's declared settings (run_params.cpp): --tolerance, --no-thin, --allow-partial,
  // --cruise-speed, --hover-speed.
  DeclaredOptions settings;
  bool quiet = false;
};

int runExport(const ExportOptions& opt) {
  applyQuiet(opt.quiet);
  const auto format = parseExportFormat(opt.format);
  if (!format) throw InputError("--format: '" + opt.format + "' is not one of plan, wpl, geojson, kml, csv, html");
  ExportConfig cfg;
  if (!opt.home.empty()) cfg.home = parseGeoPoint(opt.home, "--home");
  if (opt.firmware == "px4") cfg.firmware = Firmware::Px4;
  else if (opt.firmware == "ardupilot") cfg.firmware = Firmware::ArduPilot;
  else throw InputError("--firmware: '" + opt.firmware + "' is not one of px4, ardupilot");
  opt.settings.apply(cfg);  // range-checked by the options

  PathDocument doc = loadPathDocument(opt.path);
  if (!opt.raw_path.empty()) attachRawPath(doc, loadPathDocument(opt.raw_path));
  std::filesystem::path out = opt.out;
  if (out.empty()) out = std::filesystem::path(opt.path).replace_extension(std::string(defaultExtension(*format)));
  refuseOutputOverInput(out, {opt.path, opt.raw_path});
  std::FILE* const so = summaryStream(out.string());
  const ExportSummary s = exportPath(doc, *format, cfg, out);
  if (opt.quiet) return 0;
  std::fprintf(so, "format     %s\n", std::string(toString(s.format)).c_str());
  std::fprintf(so, "waypoints  %zu of %zu", s.written_waypoints, s.input_waypoints);
  if (*format != ExportFormat::Html && cfg.thin)
    std::fprintf(so, " (thinned at %.3f m; %zu shortcuts refused by the obstacle check)", cfg.thinning.tolerance,
                s.rejected_shortcuts);
  std::fprintf(so, "\nwritten    %s\n", s.file.string().c_str());
  return 0;
}

}  // namespace

void addExportCommand(CLI::App& app, CommandContext& ctx) {
  auto opt = std::make_shared<ExportOptions>();
  auto* sub = app.add_subcommand("export", "Export path.json for mission tools (QGC .plan, WPL), GIS (GeoJSON, KML), CSV or a 3D viewer");
  sub->add_option("--path", opt->path, "Path document (gapf.path v1) from gapf plan or gapf run")->required();
  sub->add_option("--format", opt->format, "plan | wpl | geojson | kml | csv | html")->required();
  sub->add_option("--raw-path", opt->raw_path, "html: also show this path (the same scenario planned with post-processing off)");
  sub->add_option("--out", opt->out, "Output file (default: beside --path with the format's extension)");
  sub->add_option("--home", opt->home,
                  "Home point lat,lon,alt (degrees, degrees, metres): the ENU origin; default: the document's \"home\"");
  opt->settings.add(*sub, ExportConfig{}, {"thinning.tolerance"});
  opt->settings.add(*sub, ExportConfig{}, {"thin"});
  opt->settings.add(*sub, ExportConfig{}, {"allow_partial"});
  sub->add_option("--firmware", opt->firmware, "px4 (firmwareType 12) | ardupilot (3), for .plan")->capture_default_str();
  opt->settings.add(*sub, ExportConfig{}, {"cruise_speed", "hover_speed"});
  addQuietFlag(*sub, opt->quiet);
  sub->callback([opt, &ctx] { ctx.exit_code = runExport(*opt); });
}

}  // namespace gapf::pipeline
