// gapf plot: pictures of a path document (top and side PNG views) and the overlay video of a
// `gapf detect --annotate` run (pipeline/README-export.md).
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/commands.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/run_params.hpp"
#include "cli_checks.hpp"
#include "cli_params.hpp"
#include "common_flags.hpp"

#include <cstdio>
#include <memory>

namespace gapf::pipeline {
namespace {

struct PlotOptions {
  std::string path;
  std::string raw_path;
  std::string out = ".";
  std::string stem;
  DeclaredOptions settings;  // PlotConfig (run_params.cpp): --size, --no-tree, --no-threat
  std::string detect_summary;
  std::string video;
  double fps = 5.0;
  bool quiet = false;
};

int runPlot(const PlotOptions& opt) {
  applyQuiet(opt.quiet);
  if (opt.path.empty() && opt.detect_summary.empty())
    throw InputError("give --path (top/side pictures) or --detect-summary with --video (overlay video)");
  if (!opt.path.empty()) {
    PathDocument doc = loadPathDocument(opt.path);
    if (!opt.raw_path.empty()) attachRawPath(doc, loadPathDocument(opt.raw_path));
    PlotConfig cfg;
    opt.settings.apply(cfg);
    const PlotFiles files = plotPath(doc, opt.out, cfg, opt.stem);
    if (!opt.quiet) std::printf("written    %s\nwritten    %s\n", files.top.string().c_str(), files.side.string().c_str());
  }
  if (!opt.detect_summary.empty()) {
    if (opt.video.empty()) throw InputError("--detect-summary needs --video OUT.avi");
    if (!(opt.fps > 0.0)) throw InputError("--fps must be > 0");
    const std::size_t frames = writeOverlayVideo(opt.detect_summary, opt.video, opt.fps);
    if (!opt.quiet) std::printf("written    %s (%zu frames)\n", opt.video.c_str(), frames);
  }
  return 0;
}

}  // namespace

void addPlotCommand(CLI::App& app, CommandContext& ctx) {
  auto opt = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand("plot", "Draw a path document (top and side PNG views) or a detection overlay video");
  sub->add_option("--path", opt->path, "Path document (gapf.path v1); --tree at planning time adds the RRT tree");
  sub->add_option("--raw-path", opt->raw_path,
                  "The same scenario planned with post-processing off: drawn with its sub-goal escapes");
  sub->add_option("--out", opt->out, "Output folder for <name>-top.png and <name>-side.png")->capture_default_str();
  sub->add_option("--stem", opt->stem, "File name stem (default: the scenario/sequence name)");
  opt->settings.add(*sub, PlotConfig{}, {"size_px", "tree", "threat"});
  sub->add_option("--detect-summary", opt->detect_summary, "summary.json of a `gapf detect --annotate` run");
  sub->add_option("--video", opt->video, "Overlay video to write (MJPG .avi)");
  sub->add_option("--fps", opt->fps, "Overlay video frame rate")->capture_default_str()->check(finiteIn(0.0, 1000.0, true));
  addQuietFlag(*sub, opt->quiet);
  sub->callback([opt, &ctx] { ctx.exit_code = runPlot(*opt); });
}

}  // namespace gapf::pipeline
