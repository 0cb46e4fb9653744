#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds stance and
# runs every test (unit, CLI and integration) through ctest.
#   deploy/run-tests.sh [extra ctest arguments]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
cd "$build"
ctest --output-on-failure --timeout 900 -j"$(nproc)" "$@"
