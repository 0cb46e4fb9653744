#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds stance and
# runs every test (unit, CLI and integration) through ctest.
#   deploy/run-tests.sh [extra ctest arguments]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
cd "$build"
# Every test but the failover ones, then those with a second attempt: they
# kill a primary under Deadline QoS with nine processes on the machine, and on
# a 2-core VM about one Phase II failover run in four misses a check (a
# command 20-57 ms late, or a fallback or safe tick; docs/benchmarks.md). A
# failed first attempt is printed in full; two failures in a row fail the run.
rc=0
ctest --output-on-failure --timeout 900 -j"$(nproc)" -LE failover "$@" || rc=$?
ctest --output-on-failure --timeout 900 -L failover --repeat until-pass:2 "$@" || rc=$?
exit "$rc"
