// gapf telemetry: parse a pose file, DJI SRT or a folder of photos (their metadata) alone and write its camera track (CSV, GeoJSON or
// KML), so that users can check the telemetry before they trust a map.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/track.hpp"
#include "cli_checks.hpp"
#include "cli_params.hpp"
#include "common_flags.hpp"
#include "gapf/mapping/params.hpp"

#include <cstdio>

namespace gapf::pipeline {
namespace {

struct TelemetryOptions {
  std::string input, format, out, home, pose;
  DeclaredOptions srt;  // mapping::SrtConfig: --altitude
  bool quiet = false;
};

int telemetryCommand(const TelemetryOptions& o) {
  std::string format = o.format;
  if (format.empty()) {
    const auto dot = o.out.rfind('.');
    format = dot == std::string::npos ? "csv" : o.out.substr(dot + 1);
    if (format != "geojson" && format != "kml" && format != "json") format = "csv";
    if (format == "json") format = "geojson";
  }
  if (format != "csv" && format != "geojson" && format != "kml") throw InputError("--format must be csv, geojson or kml, got '" + format + "'");
  applyQuiet(o.quiet);
  TelemetrySettings settings;
  mapping::SrtConfig given;
  o.srt.apply(given);
  settings.altitude_m = given.altitude_m;
  if (!o.pose.empty()) {
    const mapping::FixedPose p = mapping::parseFixedPose(o.pose, "--pose");  // ALT unused here
    settings.attitude = mapping::AttitudeDefaults{p.heading_deg, p.pitch_deg, p.roll_deg, true};
  }
  std::optional<mapping::HomePoint> home;
  if (!o.home.empty()) home = mapping::parseHomePoint(o.home, "--home");
  refuseOutputOverInput(o.out, {o.input});
  settings.ground_altitude_given = home && home->ground_abs_alt_m;
  mapping::TelemetryTrack track = loadTelemetryFile(o.input, settings);
  const auto geo = mapping::geoFrameFor(track, home);
  track.resolve(geo);
  const std::vector<TrackRow> rows = rowsOfTrack(track);
  if (format == "csv") writeFileAtomically(o.out, trackCsv(rows, geo));
  else if (format == "geojson") writeFileAtomically(o.out, trackGeoJson(rows, geo).dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  else writeFileAtomically(o.out, trackKml(rows, geo));
  const auto facts = telemetryJson(track, home, rows);
  if (o.quiet) return 0;
  std::FILE* const so = summaryStream(o.out);
  std::fprintf(so, "%s: %s, %s; %zu poses", o.input.c_str(), track.info.format.c_str(), track.info.dialect.c_str(), track.poses().size());
  if (!track.info.skipped.empty())
    std::fprintf(so, ", %zu of %d blocks skipped (first: block %d: %s), %d interpolated", track.info.skipped.size(),
                track.info.blocks_total, track.info.skipped.front().number, track.info.skipped.front().reason.c_str(),
                facts["frames_interpolated"].get<int>());
  if (!track.info.files_skipped.empty())
    std::fprintf(so, ", %zu photos left out (first: %s: %s)", track.info.files_skipped.size(), track.info.files_skipped.front().first.c_str(),
                track.info.files_skipped.front().second.c_str());
  std::fprintf(so, "; altitude %s (%s, ground: %s) -> %s\n", track.info.altitude_field.c_str(),
              facts["altitude_reference"]["reference"].get<std::string>().c_str(),
              facts["altitude_reference"]["ground"].get<std::string>().c_str(), o.out.c_str());
  return 0;
}

}  // namespace

void addTelemetryCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<TelemetryOptions>();
  auto* sub = app.add_subcommand("telemetry", "Parse a pose file, DJI SRT or photo folder alone and write the camera track");
  sub->add_option("--input", o->input, "Pose file (.jsonl/.csv), DJI .srt, or a folder of photos with GPS metadata")->required();
  sub->add_option("--out", o->out, "Output file")->required();
  sub->add_option("--format", o->format, "csv|geojson|kml (default: from --out's extension, else csv)");
  sub->add_option("--home", o->home, "Home point LAT,LON[,GROUND_ALT]: origin of the local ENU frame");
  o->srt.add(*sub, mapping::SrtConfig{}, {"altitude_m"});
  sub->add_option("--pose", o->pose, "ALT[,PITCH[,HEADING[,ROLL]]]: the angles the telemetry lacks (ALT unused)");
  addQuietFlag(*sub, o->quiet);
  sub->callback([o, &ctx] { ctx.exit_code = telemetryCommand(*o); });
}

}  // namespace gapf::pipeline
