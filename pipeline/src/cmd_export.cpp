// gapf export: path.json -> a mission-tool, GIS or viewer file (pipeline/README-export.md).
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/export.hpp"
#include "cli_checks.hpp"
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
  double tolerance = 0.5;
  bool thin = true;
  bool allow_partial = false;
  double cruise_speed = 15.0;
  double hover_speed = 5.0;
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
  if (!(opt.tolerance >= 0.0)) throw InputError("--tolerance must be >= 0");
  if (!(opt.cruise_speed > 0.0) || !(opt.hover_speed > 0.0)) throw InputError("--cruise-speed and --hover-speed must be > 0");
  cfg.thin = opt.thin;
  cfg.allow_partial = opt.allow_partial;
  cfg.thinning.tolerance = opt.tolerance;
  cfg.cruise_speed = opt.cruise_speed;
  cfg.hover_speed = opt.hover_speed;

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
  sub->add_option("--tolerance", opt->tolerance, "Thinning tolerance [m] (Ramer-Douglas-Peucker, obstacle-checked)")
      ->capture_default_str()->check(finiteIn(0.0, 1000.0));
  sub->add_flag("!--no-thin", opt->thin, "Keep every waypoint");
  sub->add_flag("--allow-partial", opt->allow_partial,
                "Export a path whose status is not exact (partial, too_few_frames, unobserved, ...), marked partial");
  sub->add_option("--firmware", opt->firmware, "px4 (firmwareType 12) | ardupilot (3), for .plan")->capture_default_str();
  sub->add_option("--cruise-speed", opt->cruise_speed, ".plan cruiseSpeed [m/s]")->capture_default_str()->check(finiteIn(0.0, 1000.0, true));
  sub->add_option("--hover-speed", opt->hover_speed, ".plan hoverSpeed [m/s]")->capture_default_str()->check(finiteIn(0.0, 1000.0, true));
  addQuietFlag(*sub, opt->quiet);
  sub->callback([opt, &ctx] { ctx.exit_code = runExport(*opt); });
}

}  // namespace gapf::pipeline
