// gapf-render: synthetic aerial frames with exact ground truth (training data, test input and
// the bundled sample sequence). See tools/scene/README.md.
#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/scene/dataset.hpp"
#include "gapf/scene/formats.hpp"
#include "gapf/scene/real_scale.hpp"
#include "gapf/scene/world_json.hpp"
#include "dji_survey.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cctype>
#include <chrono>
#include <exception>
#include <iostream>

namespace {

using namespace gapf;
using namespace gapf::scene;

void addDataset(CLI::App& app, DatasetConfig& c) {
  auto* cmd = app.add_subcommand("dataset", "Random frames with YOLO labels for detector training");
  cmd->add_option("--out", c.out, "output directory")->required();
  cmd->add_option("--count", c.count, "number of frames")->required();
  cmd->add_option("--seed", c.seed, "dataset seed (frame i derives its own seed from it)")->required();
  cmd->add_option("--size", c.size, "square frame size [px]")->capture_default_str();
  cmd->add_option("--world-per-frames", c.world_per_frames, "consecutive frames sharing one world")->capture_default_str();
  cmd->add_option("--supersample", c.supersample, "rays per pixel side (anti-aliasing; cost grows as its square)")->capture_default_str();
  cmd->add_option("--threads", c.threads, "shading threads per frame (output does not depend on it)")->capture_default_str();
  static std::string style = "classic";
  cmd->add_option("--style", style, "classic | real (town worlds and the real-photo look, views 20-150 m)")
      ->check(CLI::IsMember({"classic", "real"}))->capture_default_str();
  cmd->callback([&c] { writeDataset(style == "real" ? realStyle(c) : c); });
}

void addSequence(CLI::App& app, SequenceConfig& c, std::string& home) {
  auto* cmd = app.add_subcommand("sequence", "A flight line over one world: frames, poses, telemetry, ground truth");
  cmd->add_option("--out", c.out, "output directory")->required();
  cmd->add_option("--frames", c.frames, "number of frames")->capture_default_str();
  cmd->add_option("--seed", c.seed, "seed of the world and the look")->capture_default_str();
  cmd->add_option("--world", c.world_file, "world.json to fly over (default: generate from --seed)");
  cmd->add_option("--width", c.width)->capture_default_str();
  cmd->add_option("--height", c.height)->capture_default_str();
  cmd->add_option("--hfov", c.hfov_deg, "horizontal field of view [deg]")->capture_default_str();
  cmd->add_option("--altitude", c.altitude, "flight height above ground [m]")->capture_default_str();
  cmd->add_option("--pitch", c.pitch_deg, "gimbal pitch [deg], -90 = nadir")->capture_default_str();
  cmd->add_option("--heading", c.heading_deg, "flight and camera heading [deg from north]")->capture_default_str();
  cmd->add_option("--speed", c.speed, "ground speed [m/s]")->capture_default_str();
  cmd->add_option("--fps", c.fps, "frames per second")->capture_default_str();
  cmd->add_option("--turn-rate", c.turn_rate_deg_s, "constant turn [deg/s, clockwise]: an arc instead of a line")->capture_default_str();
  cmd->add_option("--home", home, "home point lat,lon,alt (WGS84, alt ellipsoidal)")->capture_default_str();
  cmd->add_option("--supersample", c.supersample)->capture_default_str();
  cmd->add_option("--threads", c.threads, "shading threads per frame")->capture_default_str();
  cmd->add_option("--start-time", c.start_time, "UTC time of the first frame, \"YYYY-MM-DD HH:MM:SS\"")->capture_default_str();
  cmd->callback([&c, &home] {
    double lat = 0, lon = 0, alt = 0;
    char extra = 0;
    if (std::sscanf(home.c_str(), "%lf,%lf,%lf%c", &lat, &lon, &alt, &extra) != 3 || std::abs(lat) > 90 ||
        std::abs(lon) > 180)
      throw std::invalid_argument("--home: expected lat,lon,alt (degrees, degrees, metres), got \"" + home + "\"");
    c.home_lat = lat, c.home_lon = lon, c.home_alt = alt;
    writeSequence(c);
  });
}

struct FrameArgs {
  std::string world, out, camera;
  std::vector<double> pose;  // x y z heading pitch roll
  int width = 640, height = 640;
  double hfov = 70.0;
  std::uint64_t seed = 1;
  int supersample = 2;
  int threads = 1;
};

void addFrame(CLI::App& app, FrameArgs& a) {
  auto* cmd = app.add_subcommand("frame", "Render one frame of a world.json from a pose");
  cmd->add_option("--world", a.world, "world.json")->required();
  cmd->add_option("--pose", a.pose, "x y z heading_deg pitch_deg roll_deg (ENU metres, degrees)")->required()->expected(6);
  cmd->add_option("--out", a.out, "output image (.jpg/.png); boxes go to <out>.boxes.json")->required();
  cmd->add_option("--camera", a.camera, "camera.json (default: --width/--height/--hfov)");
  cmd->add_option("--width", a.width)->capture_default_str();
  cmd->add_option("--height", a.height)->capture_default_str();
  cmd->add_option("--hfov", a.hfov)->capture_default_str();
  cmd->add_option("--seed", a.seed)->capture_default_str();
  cmd->add_option("--supersample", a.supersample)->capture_default_str();
  cmd->add_option("--threads", a.threads)->capture_default_str();
  cmd->callback([&a] {
    const SceneWorld world = loadWorld(a.world);
    const CameraIntrinsics K = a.camera.empty()
                                   ? CameraIntrinsics::fromHorizontalFov(a.width, a.height, a.hfov)
                                   : cameraFromJson(nlohmann::json::parse(readFile(a.camera)), a.camera);
    RenderConfig rc;
    rc.supersample = a.supersample;
    rc.threads = a.threads;
    const Transform T_W_C = cameraPose(Vec3(a.pose[0], a.pose[1], a.pose[2]), a.pose[3], a.pose[4], a.pose[5]);
    const auto t0 = std::chrono::steady_clock::now();
    const RenderedFrame r = render(world, K, T_W_C, rc, a.seed);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::vector<uchar> buf;
    std::string ext = std::filesystem::path(a.out).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".jpg" && ext != ".jpeg" && ext != ".png" && ext != ".bmp")
      throw std::invalid_argument("--out: use a .jpg, .png or .bmp file name, got \"" + a.out + "\"");
    if (!cv::imencode(ext, r.bgr, buf)) throw std::runtime_error("cannot encode " + a.out);
    writeFileAtomically(a.out, std::string(buf.begin(), buf.end()));
    nlohmann::json boxes = nlohmann::json::array();
    for (const auto& b : r.boxes) boxes.push_back(boxToJson(b));
    writeFileAtomically(a.out + ".boxes.json", boxes.dump(1) + "\n");
    log::info("frame {}: {}x{} in {:.0f} ms, {} boxes", a.out, K.width, K.height, ms, r.boxes.size());
  });
}

}  // namespace

void addRealScale(CLI::App& app, RealScaleConfig& c) {
  auto* cmd = app.add_subcommand("real-scale", "The real-scale sample: a long line as MP4 + noisy DJI SRT, truth apart (data/README-real-scale.md)");
  cmd->add_option("--out", c.out, "output directory")->required();
  cmd->add_option("--seed", c.seed, "seed of the world, the look and the telemetry noise")->capture_default_str();
  cmd->add_option("--frames", c.frames, "number of frames")->capture_default_str();
  cmd->add_option("--length", c.length_m, "flight line length [m]")->capture_default_str();
  cmd->add_option("--altitude", c.altitude_m, "flight height above ground [m]")->capture_default_str();
  cmd->add_option("--gps-sigma", c.gps_sigma_m, "GNSS error, 1 sigma per axis [m]")->capture_default_str();
  cmd->add_option("--heading-sigma", c.heading_sigma_deg, "heading error, 1 sigma [deg]")->capture_default_str();
  cmd->add_option("--threads", c.threads, "shading threads per frame (output does not depend on it)")->capture_default_str();
  cmd->add_flag("--keep-frames", c.keep_frames, "keep truth/frames/*.jpg after encoding the MP4");
  cmd->callback([&c] { writeRealScaleSample(c); });
}

int main(int argc, char** argv) {
  CLI::App app{"gapf-render: synthetic aerial frames of trees, poles, signs and buildings with exact ground truth"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")->capture_default_str();
  app.parse_complete_callback([&] { gapf::log::setLevel(gapf::log::parseLevel(log_level)); });
  DatasetConfig dataset;
  SequenceConfig sequence;
  std::string home = "47.397742,8.545594,488.0";
  FrameArgs frame;
  addDataset(app, dataset);
  addSequence(app, sequence, home);
  addFrame(app, frame);
  RealScaleConfig real_scale;
  addRealScale(app, real_scale);
  DjiSurveyConfig dji_survey;
  addDjiSurveyCommand(app, dji_survey);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "gapf-render: error: " << e.what() << "\n";
    return 2;
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "gapf-render: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gapf-render: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
