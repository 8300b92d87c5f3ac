#!/usr/bin/env bash
# CI check of the CMake package (README "Install"): installs the already built tree to a temporary
# prefix, builds tools/downstream-example against it with find_package(gapf), runs it, and runs
# the installed `gapf detect` without --model from outside the source tree (the bundled model is
# found beside the relocated executable, in <prefix>/share/gapf).
#   check-install.sh [BUILD_DIR]   (default: build; it must be built: cmake --install builds nothing)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s)

prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log"
echo "check-install: installed $(wc -l <"$tmp/install.log") files to a temporary prefix:"
(cd "$prefix" && find . -type f | cut -d/ -f2-3 | sort | uniq -c | sed 's/^/  /')

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$root/tools/downstream-example" -B "$tmp/example" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >"$tmp/configure.log" ||
  { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/example" -j"$(nproc)" >"$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
echo "check-install: downstream example built against $(grep -o 'gapf_DIR:PATH=.*' "$tmp/example/CMakeCache.txt" | sed "s|$tmp|<tmp>|")"
echo "check-install: all $(grep -c '^#include' "$tmp/example/all_headers.cpp") installed headers compile in one translation unit"
"$tmp/example/downstream-example"

# The installed executable, moved away from where it was installed and run where there is no
# models/ folder: the default model resolves from <exe>/../share/gapf.
mv "$prefix" "$tmp/moved"
frame="$(ls "$root"/data/sample/flight-01/frames/* | head -1)"
(cd "$tmp" && "$tmp/moved/bin/gapf" --log-level info detect --input "$frame" >"$tmp/detect.jsonl" 2>"$tmp/detect.log")
# The build's checkout is the last fallback; the relocated prefix must be found first.
grep -q "model: $tmp/moved/share/gapf/models/" "$tmp/detect.log" ||
  { echo "check-install: the default model did not resolve from the relocated prefix" >&2; cat "$tmp/detect.log" >&2; exit 1; }
grep -q '"detections"' "$tmp/detect.jsonl" || { echo "check-install: gapf detect printed no detections record" >&2; cat "$tmp/detect.jsonl" >&2; exit 1; }
echo "check-install: relocated gapf detect without --model: $(grep -c . "$tmp/detect.jsonl") record(s)"
echo "check-install: ok ($(($(date +%s) - t0)) s)"
