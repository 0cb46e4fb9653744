#!/usr/bin/env bash
# Installs the Debian packages and builds stance (Release) into
# ${STANCE_BUILD_DIR:-<repo>/build}. Shared by run-demo.sh and run-tests.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/install-deps.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSTANCE_BUILD_BENCH=ON
cmake --build "$build" -j"$(nproc)"
