#!/usr/bin/env bash
# Installs the Debian 12 packages gapf needs that are missing (run as root).
#   install-deps.sh          build + run dependencies
#   install-deps.sh --tests  also what the test suite needs (gdal-bin for ogrinfo, chromium; slurm-wlm,
#                            munge and python3-yaml for the one-node Slurm test, tests/cluster/;
#                            dpkg-dev and file for the .deb's Depends from dpkg-shlibdeps, check-deb.sh)
#   install-deps.sh --sanitize  also clang 14 and its runtimes (sanitize.sh); both flags: one apt-get run
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev nlohmann-json3-dev libspdlog-dev libcli11-dev
  liboctomap-dev libdynamicedt3d-dev libgeographiclib-dev libexiv2-dev libgdal-dev
  libopencv-dev libonnx-dev libprotobuf-dev protobuf-compiler
  libgtest-dev libbenchmark-dev libompl-dev
  libnanoflann-dev
)
for flag in "$@"; do
  case "$flag" in
    --tests) packages+=(gdal-bin chromium slurm-wlm munge python3-yaml dpkg-dev file) ;;
    --sanitize) packages+=(clang-14 libclang-rt-14-dev gdal-bin chromium) ;;  # sanitize.sh: clang 14, its sanitizer and libFuzzer runtimes
    *) echo "gapf: error: install-deps.sh: unknown option $flag (--tests, --sanitize)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "gapf: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "gapf: error: installing packages needs root (run as root or with sudo)" >&2
    exit 2
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
