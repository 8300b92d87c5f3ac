#!/usr/bin/env bash
# `gapf run --keyframes auto` against `all` on a rendered 900-frame, 30 fps flight (30 s at 3 m/s,
# 90 m: a longer line makes gapf run's voxel map exceed its cell limit; 640x360; over the bundled
# sample's world, seed 3, so its mission fits), scored against the ground truth:
# frames detected, frames/s end to end, recall, median position error, true clearance. Both runs
# use the 320 model (models/gapf-yolov8n-320.onnx) to keep the all-frames run affordable.
# The flight is rendered once into DIR (default /tmp/gapf-flight-900) and not kept in the repo.
#   usage: tools/bench/keyframes-30fps.sh [BUILD_DIR] [DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
dir=${2:-/tmp/gapf-flight-900}
if [[ ! -s $dir/flight/gt_boxes.jsonl ]]; then
  "$build/tools/scene/gapf-render" sequence --out "$dir/flight" --frames 900 --fps 30 --speed 3 \
    --width 640 --height 360 --supersample 1 --seed 3
fi
# The sample's mission (5 m above the ground) starts inside obstacles that the 320 model maps on
# this flight (large false buildings); 16 m clears every mapped top near start and goal.
cat > "$dir/mission.json" <<'JSON'
{"start": {"enu": [-28.0, -26.0, 16.0]}, "goal": {"enu": [5.0, 25.0, 16.0]}}
JSON
GAPF_KEYFRAMES_MISSION=$dir/mission.json GAPF_KEYFRAMES_FLIGHT=$dir/flight GAPF_KEYFRAMES_SWEEP=${GAPF_KEYFRAMES_SWEEP-"auto:1,10,0.75 auto:3,10,0.75 auto:5,10,0.75 auto:100,100,0.75 step:30"} "$build/tests/pipeline/pipeline_test_keyframes" \
  --gtest_filter='KeyframeFlight.*'
