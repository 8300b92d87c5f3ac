#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, builds, runs ctest.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bash "$here/install-deps.sh" --tests
bash "$here/build.sh"
cd "$here/../../build"
ctest -LE benchmark --output-on-failure -j"$(nproc)" --timeout 900
