#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds stance and
# runs every test (unit, CLI and integration) through ctest.
#   deploy/run-tests.sh [extra ctest arguments]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
cd "$build"
# Every test but the failover and hot-swap ones (label "retry"), then those
# with a second attempt. They kill or replace a stage of a running set, or
# race a 1 ms writer against a 5 ms deadline, and on a 2-core VM they are
# timing-sensitive: about one Phase II failover run in four misses a check
# (a command 20-57 ms late, or a fallback or safe tick), one hot swap of
# actuation in nine saw the old instance take more than 2 s to stop on
# SIGTERM, and the bus's failover unit test sometimes lets 40 standby samples
# through where it allows 20 (docs/benchmarks.md, "Flaky tests"). A failed first
# attempt is printed in full; two failures in a row fail the run.
rc=0
ctest --output-on-failure --timeout 900 -j"$(nproc)" -LE retry "$@" || rc=$?
ctest --output-on-failure --timeout 900 -L retry --repeat until-pass:2 "$@" || rc=$?
exit "$rc"
