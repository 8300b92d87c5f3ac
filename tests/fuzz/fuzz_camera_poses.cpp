// A camera file and a pose file read together, as gapf run does for a sequence: the camera
// (mapping::loadCameraFile), the poses (mapping::loadPoseFile, then resolve), and each pose's
// ground footprint with that camera (pipeline::GroundCoverage) and its keyframe test
// (pipeline::KeyframeSelector). Input layout: byte 0 picks CSV or JSON lines; bytes 1-2 (little
// endian) the camera part's length (modulo what is left); the camera, then the pose file.
#include "fuzz_util.hpp"
#include "gapf/mapping/camera_file.hpp"
#include "gapf/mapping/telemetry.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/pipeline/keyframes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  const bool csv = (data[0] & 1) != 0;
  const size_t rest = size - 3;
  const size_t camera_len = rest == 0 ? 0 : (static_cast<size_t>(data[1]) | (static_cast<size_t>(data[2]) << 8)) % (rest + 1);
  const uint8_t* camera = data + 3;
  const uint8_t* poses = camera + camera_len;
  const size_t poses_len = rest - camera_len;
  try {
    const gapf::CameraIntrinsics k = gapf::mapping::loadCameraFile(gapf::fuzz::inputFile(camera, camera_len, ".cam.json"));
    auto track = gapf::mapping::loadPoseFile(gapf::fuzz::inputFile(poses, poses_len, csv ? ".csv" : ".jsonl"));
    track.resolve(gapf::mapping::geoFrameFor(track));
    gapf::pipeline::GroundCoverage coverage(0.0, 150.0);
    gapf::pipeline::KeyframeSelector keys(gapf::pipeline::KeyframeConfig{}, true);
    keys.setCamera(k);
    int i = 0;
    for (const auto& p : track.poses()) {
      if (!p.p_W) continue;
      coverage.addFrame(k, gapf::mapping::cameraPoseOf(p));
      if (keys.wants(p)) keys.accept(i, p);
      ++i;
    }
    std::vector<gapf::Vec3> path;
    for (const auto& p : track.poses())
      if (p.p_W) path.push_back(*p.p_W);
    if (path.size() >= 2) (void)coverage.assess(path, path.front(), path.back());
  } catch (const std::exception&) {
  }
  return 0;
}
