#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds stance and
# runs every test (unit, CLI and integration) through ctest, then the same
# libraries built without DDS (deploy/pure-build.sh), then the fuzz
# targets briefly (deploy/fuzz.sh), then the unit tests under ASan + UBSan and
# the bus tests under TSan (deploy/sanitize.sh, two more build trees).
#   deploy/run-tests.sh [extra ctest arguments]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/deploy/build.sh"
build="${STANCE_BUILD_DIR:-$here/build}"
cd "$build"
# Every test but the failover and hot-swap ones (label "retry"), then those
# with a second attempt. They kill or replace a stage of a running set, or
# race a 1 ms writer against a 3.5 ms deadline, and on a 2-core VM they are
# timing-sensitive. The RT throttling stalls behind most failover misses are
# fixed; still seen: an actuation instance that never gets robot_state (about
# 1 run in 30), the old instance of a hot swap slow to stop on SIGTERM, and
# the bus's failover unit test letting 40 standby samples through where it
# allows 20 (docs/benchmarks.md, "Flaky tests"). A failed first attempt is
# printed in full; two failures in a row fail the run.
rc=0
# What failed, again at the very end of the run: a CI log shown only in part
# (its head and its tail) then still names the failed checks. Each ctest
# phase's LastTest.log: the integration tests' FAIL lines, GoogleTest's
# failure lines and the ctest summary, first attempts of retried tests too.
failures=$(mktemp)
trap 'rm -f "$failures"' EXIT
note_failures() {
  local log="$build/Testing/Temporary/LastTest.log" phase=$1
  [ -f "$log" ] || return 0
  grep -E "^\[[a-z_0-9]+\] FAIL|: Failure$|^(Expected|Which is|  Actual|Value of): |^[[:space:]]+(Expected|Which is|Actual): " "$log" \
    | head -40 | sed "s/^/  $phase: /" >>"$failures" || true
}
ctest --output-on-failure --timeout 900 -j"$(nproc)" -LE retry "$@" || { rc=1; note_failures main; }
ctest --output-on-failure --timeout 900 -L retry --repeat until-pass:2 "$@" || rc=$?
note_failures retry  # a first attempt that failed shows here even when the second passed
# The pure libraries alone (STANCE_WITH_DDS=OFF, Fast DDS hidden from CMake):
# configure, build and their tests in build-pure/ (docs/architecture.md).
if [ "${STANCE_PURE_BUILD:-1}" != 0 ]; then
  "$here/deploy/pure-build.sh" "$here/build-pure" || rc=$?
fi
# The libFuzzer targets (clang, ASan + UBSan, a second build tree), a short
# run each from the repository's seeds; STANCE_FUZZ_SECONDS=0 skips them.
fuzz_seconds=${STANCE_FUZZ_SECONDS:-20}
if [ "$fuzz_seconds" -gt 0 ]; then
  "$here/deploy/fuzz.sh" all "$fuzz_seconds" || rc=$?
fi
# The unit and CLI tests under ASan + UBSan, the bus and sim-node tests under
# TSan (gcc, -O1, build-asan/ and build-tsan/); STANCE_SANITIZE=0 skips them.
if [ "${STANCE_SANITIZE:-1}" != 0 ]; then
  "$here/deploy/sanitize.sh" all || rc=$?
fi
if [ -s "$failures" ]; then
  echo "---- run-tests.sh: failed checks of the ctest phases (exit $rc) ----"
  cat "$failures"
fi
exit "$rc"
