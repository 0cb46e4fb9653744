#!/usr/bin/env bash
# deploy/sanitize.sh [asan|tsan|all]: stance's tests under the sanitizers,
# each in a build tree of its own (gcc, -O1 -g1, STANCE_SANITIZE; no
# benchmarks), then one JSON line per sanitizer on stdout: tests run, passed,
# failed, skipped, sanitizer findings, build and run seconds.
#
#   asan  ASan + UBSan (${STANCE_ASAN_BUILD_DIR:-<repo>/build-asan}): every
#         unit test and CLI test (targets stance-unit-tests, stance-cli-tests);
#         not the launched sets (labels integration, interop), which the
#         normal tree runs.
#   tsan  TSan (${STANCE_TSAN_BUILD_DIR:-<repo>/build-tsan}): the bus tests
#         (tests/bus: DDS in one process, failover QoS, conversions) and the
#         stages' libraries on the bus (tests/nodes: threads and DDS) and the
#         simulator's node (tests/sim_node: its tick loop against the command
#         reader's callback).
#   all   both (the default).
#
# An undefined-behaviour report, an ASan or LSan error and a TSan warning each
# end the process that hit it (halt_on_error); every report is kept in
# <build>/sanitizer-logs/ and its first lines are printed on stderr.
# Suppressions, only for reports inside the Debian libraries we do not build:
# tests/sanitizers/ (each one says why). Tests labelled retry get a second
# attempt, as in deploy/run-tests.sh; a report on any attempt still counts.
# STANCE_SANITIZE_JOBS sets the build and ctest parallelism (default nproc).
#
# Exit: 0 clean, 1 a failed test, a sanitizer report or a build failure,
# 2 bad arguments.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage() { sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; }
case "${1:-all}" in
  -h | --help) usage; exit 0 ;;
  asan) modes=(asan) ;;
  tsan) modes=(tsan) ;;
  all) modes=(asan tsan) ;;
  *) echo "sanitize.sh: unknown mode '$1' (asan, tsan or all; --help)" >&2; exit 2 ;;
esac
[ $# -le 1 ] || { echo "sanitize.sh: one argument at most (asan, tsan or all; --help)" >&2; exit 2; }
jobs=${STANCE_SANITIZE_JOBS:-$(nproc)}
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "sanitize.sh: STANCE_SANITIZE_JOBS must be a positive integer" >&2; exit 2; }
supp="$here/tests/sanitizers"
say() { echo "sanitize.sh: $*" >&2; }

# run_mode NAME: configure, build, test, summarize one sanitizer; returns 0 or 1.
run_mode() {
  local name=$1 sanitizers build targets exclude exclude_names
  case "$name" in
    asan)
      sanitizers=address,undefined
      build="${STANCE_ASAN_BUILD_DIR:-$here/build-asan}"
      targets=(stance-unit-tests stance-cli-tests)
      # package.install_and_consume installs the whole tree, which is not
      # built here (only the unit and CLI tests are).
      exclude='integration|package'
      exclude_names='^interop[.]' ;;
    tsan)
      sanitizers=thread
      build="${STANCE_TSAN_BUILD_DIR:-$here/build-tsan}"
      targets=(stance_bus_convert_test stance_bus_dds_test stance_bus_failover_test stance_actuation_node_test stance_estimator_node_test stance_contact_nodes_test sim_node_test)
      # Only these binaries are built here: the other GoogleTest binaries show
      # up in ctest as <target>_NOT_BUILT and are left out by name, as are the
      # CLI, interop and integration tests.
      exclude='integration|cli|package'
      exclude_names='^interop[.]|_NOT_BUILT$' ;;
  esac
  local logs="$build/sanitizer-logs"
  mkdir -p "$build"
  rm -rf "$logs" && mkdir -p "$logs"
  rm -f "$build"/junit-*.xml

  # The options hold for the build too: gtest_discover_tests runs each binary.
  # new_delete_type_mismatch=0: Fast DDS 2.9 deletes its StatisticsReaderImpl
  # (64 bytes) through RTPSReader's sized delete (56 bytes) whenever a
  # participant is deleted, inside libfastrtps; ASan has no suppression for
  # this kind of report, only the switch, which costs the sized-delete check
  # in stance's code too (tests/sanitizers/README.md).
  export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:new_delete_type_mismatch=0:log_path=$logs/asan:suppressions=$supp/asan.supp"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan:suppressions=$supp/ubsan.supp"
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 log_path=$logs/tsan suppressions=$supp/tsan.supp"

  local t0 t1 t2
  t0=$(date +%s)
  say "$name: configuring $build (STANCE_SANITIZE=$sanitizers, -O1 -g1)"
  if ! cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DSTANCE_SANITIZE="$sanitizers" \
      -DSTANCE_BUILD_BENCH=OFF -DSTANCE_BUILD_TESTS=ON >"$build/configure.log" 2>&1; then
    tail -20 "$build/configure.log" >&2; say "$name: cmake failed, see $build/configure.log"
    summary "$name" "$build" 0 0 0 0 0 1 0 0; return 1
  fi
  say "$name: building ${targets[*]} (-j$jobs)"
  if ! cmake --build "$build" -j"$jobs" --target "${targets[@]}" >"$build/build.log" 2>&1; then
    tail -30 "$build/build.log" >&2; say "$name: build failed, see $build/build.log"
    report_findings "$logs"
    summary "$name" "$build" 0 0 0 0 "$(count_findings "$logs")" 1 "$(( $(date +%s) - t0 ))" 0
    return 1
  fi
  t1=$(date +%s)
  say "$name: built in $((t1 - t0)) s; running ctest"
  "$here/deploy/clean-shm.sh" --quiet
  local rc=0
  # The interop tests (named interop.*, not all labelled) start Cyclone DDS
  # against a publisher: not unit tests. Labels are one regex in ctest 3.25.
  (cd "$build" && ctest --output-on-failure --timeout 900 -j"$jobs" -LE "$exclude|retry" -E "$exclude_names" \
     --output-junit "$build/junit-main.xml") >"$build/ctest.log" 2>&1 || rc=1
  (cd "$build" && ctest --output-on-failure --timeout 900 -L retry -LE "$exclude" -E "$exclude_names" \
     --repeat until-pass:2 --output-junit "$build/junit-retry.xml") >>"$build/ctest.log" 2>&1 || rc=1
  "$here/deploy/clean-shm.sh" --quiet
  t2=$(date +%s)
  grep -E "tests passed|tests failed|Failed|\*\*\*|Not Run|Timeout" "$build/ctest.log" | grep -v "^ *[0-9]*/[0-9]* Test .*Passed" | head -40 >&2 || true
  report_findings "$logs"
  local findings counts
  findings=$(count_findings "$logs")
  counts=$(junit_counts "$build"/junit-main.xml "$build"/junit-retry.xml)
  # shellcheck disable=SC2086
  summary "$name" "$build" $counts "$findings" 0 "$((t1 - t0))" "$((t2 - t1))"
  local failed
  failed=$(echo "$counts" | cut -d' ' -f3)
  if [ "$rc" -ne 0 ] || [ "$findings" -gt 0 ] || [ "$failed" -gt 0 ]; then
    say "$name: NOT clean (ctest log $build/ctest.log, reports $logs)"
    return 1
  fi
  say "$name: clean"
  return 0
}

# Sanitizer reports in the log folder: one file per process that reported.
count_findings() {
  cat "$1"/* 2>/dev/null | grep -cE "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:|WARNING: ThreadSanitizer" || true
}
report_findings() {
  local f
  for f in "$1"/*; do
    [ -f "$f" ] || continue
    say "report $f:"
    grep -m 1 -E "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:|WARNING: ThreadSanitizer" "$f" >&2 || true
    grep -m 8 -E "^ +#[0-9]+ " "$f" >&2 || true
  done
}
# junit_counts FILES...: "tests passed failed skipped" over ctest's JUnit
# files; a test run twice (retry) counts once, by its last attempt.
junit_counts() {
  python3 - "$@" <<'EOF'
import sys, xml.etree.ElementTree as ET
last = {}
for path in sys.argv[1:]:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        continue
    for case in root.iter("testcase"):
        status = case.get("status", "")
        if case.find("skipped") is not None or status in ("notrun", "disabled"):
            status = "skipped"
        elif case.find("failure") is not None or case.find("error") is not None or status == "fail":
            status = "failed"
        else:
            status = "passed" if status == "run" else "failed"
        last[case.get("name")] = status
n = len(last)
c = {k: sum(1 for v in last.values() if v == k) for k in ("passed", "failed", "skipped")}
print(n, c["passed"], c["failed"], c["skipped"])
EOF
}
# summary NAME BUILD TESTS PASSED FAILED SKIPPED FINDINGS BUILD_FAILED BUILD_S RUN_S
summary() {
  printf '{"sanitizer": "%s", "build_dir": "%s", "tests": %s, "passed": %s, "failed": %s, "skipped": %s, "findings": %s, "build_failed": %s, "build_seconds": %s, "run_seconds": %s}\n' \
    "$([ "$1" = asan ] && echo address+undefined || echo thread)" "$2" "$3" "$4" "$5" "$6" "$7" \
    "$([ "$8" = 1 ] && echo true || echo false)" "$9" "${10}"
}

status=0
for m in "${modes[@]}"; do
  run_mode "$m" || status=1
done
exit "$status"
