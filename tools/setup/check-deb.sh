#!/usr/bin/env bash
# CI check of the Debian packages (README "Install"), as root on a throwaway machine:
#   1. cpack -G DEB on the already built tree: gapf_<v>_<arch>.deb (executable, bundled model,
#      class maps) and gapf-dev_<v>_<arch>.deb (libraries, headers, CMake package);
#   2. dpkg -i both (apt-get install -f for missing Depends, from Debian's archive);
#   3. from a temporary folder with no source tree: `gapf run` on a copy of the bundled sample
#      without --model (the model resolves to /usr/share/gapf), path.json must say "exact";
#      and tools/downstream-example built against /usr with find_package(gapf);
#   4. dpkg -r both (also when a step fails).
# Refuses to run when a gapf package is already installed (it would remove it afterwards).
#   check-deb.sh [BUILD_DIR]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
if [[ $(id -u) -ne 0 ]]; then echo "check-deb: error: dpkg -i needs root" >&2; exit 2; fi
for p in gapf gapf-dev; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    echo "check-deb: error: package $p is already installed; remove it first (dpkg -r $p)" >&2
    exit 2
  fi
done
tmp="$(mktemp -d)"
cleanup() {
  dpkg -r gapf-dev gapf >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT
t0=$(date +%s)

(cd "$build" && cpack -G DEB -B "$tmp/deb" >"$tmp/cpack.log") || { cat "$tmp/cpack.log"; exit 1; }
debs=("$tmp"/deb/gapf_*.deb "$tmp"/deb/gapf-dev_*.deb)
for d in "${debs[@]}"; do
  echo "check-deb: $(basename "$d") $(du -h "$d" | cut -f1); Depends: $(dpkg-deb -f "$d" Depends)"
done
t1=$(date +%s)
if ! dpkg -i "${debs[@]}" >"$tmp/dpkg.log" 2>&1; then
  echo "check-deb: dpkg -i left dependencies unmet; apt-get install -f"
  apt-get install -f -y >>"$tmp/dpkg.log" 2>&1 || { cat "$tmp/dpkg.log"; exit 1; }
fi
dpkg-query -W -f='check-deb: installed ${Package} ${Version} (${Status})\n' gapf gapf-dev
echo "check-deb: /usr/share/gapf: $(cd /usr/share/gapf && find . -type f | sort | tr '\n' ' ')"

mkdir "$tmp/work"
cp -r "$root/data/sample/flight-01" "$root/data/sample/mission.json" "$tmp/work/"
cd "$tmp/work"
t2=$(date +%s)
gapf --log-level warn run --input flight-01 --mission mission.json --out out --no-timings --quiet
t3=$(date +%s)
test -f out/flight-01/path.json || { echo "check-deb: gapf run wrote no out/flight-01/path.json" >&2; exit 1; }
grep -q '"status": "exact"' out/flight-01/path.json ||
  { echo "check-deb: path.json status is not exact:" >&2; grep '"status"' out/flight-01/path.json >&2; exit 1; }
echo "check-deb: gapf run from /usr/bin without --model: path.json status exact, model $(grep -o '"file": "[^"]*onnx"' out/flight-01/path.json)"

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$root/tools/downstream-example" -B "$tmp/example" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >"$tmp/example.log" &&
  cmake --build "$tmp/example" -j"$(nproc)" >>"$tmp/example.log" || { cat "$tmp/example.log"; exit 1; }
echo "check-deb: downstream example against /usr: $("$tmp/example/downstream-example" | head -1)"
echo "check-deb: ok (cpack $((t1 - t0)) s, gapf run $((t3 - t2)) s, total $(($(date +%s) - t0)) s)"
