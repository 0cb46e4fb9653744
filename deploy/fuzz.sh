#!/usr/bin/env bash
# deploy/fuzz.sh [TARGET|all] [SECONDS]: builds stance's libFuzzer targets
# (clang-14, ASan + UBSan, ${STANCE_FUZZ_BUILD_DIR:-<repo>/build-fuzz}) and
# runs each for SECONDS (default 60) from its seed corpus, one JSON line per
# target: executions, corpus size, crashes (with their files).
#
# Targets (tests/fuzz/): fuzz_lcp_text (LCP reader + Lemke), fuzz_contact_json
# (contact JSON + Phase I + Phase II), fuzz_stand_config (stand config),
# fuzz_urdf (URDF import), fuzz_cdr (raw CDR of each IDL type through its
# conversion). Seeds: the repository's own inputs (tests/data, deploy/robots)
# and, for fuzz_cdr, one valid sample of each type that the target writes.
# The corpus grows in <build>/corpus/TARGET and is kept between runs.
#
# Exit: 0 no crash, 1 a crash (its input in <build>/crashes/, a timeout or a
# leak counts too), 2 bad arguments.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
all=(fuzz_lcp_text fuzz_contact_json fuzz_stand_config fuzz_urdf fuzz_cdr)
case "${1:-all}" in
  -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  all) targets=("${all[@]}") ;;
  *) targets=("$1")
     [[ " ${all[*]} " == *" $1 "* ]] || { echo "fuzz.sh: unknown target '$1' (${all[*]})" >&2; exit 2; } ;;
esac
seconds=${2:-60}
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -gt 0 ] || { echo "fuzz.sh: SECONDS must be a positive integer" >&2; exit 2; }
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 not found (apt-get install clang-14 libfuzzer-14-dev)" >&2; exit 1; }

build="${STANCE_FUZZ_BUILD_DIR:-$here/build-fuzz}"
if [ ! -f "$build/CMakeCache.txt" ]; then
  mkdir -p "$build"
  CC=clang-14 CXX=clang++-14 cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSTANCE_FUZZ=ON -DSTANCE_BUILD_TESTS=OFF -DSTANCE_BUILD_BENCH=OFF >"$build/configure.log" 2>&1 ||
    { echo "fuzz.sh: cmake failed, see $build/configure.log" >&2; exit 1; }
fi
echo "fuzz.sh: building ${targets[*]} in $build" >&2
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >"$build/build.log" 2>&1 ||
  { tail -20 "$build/build.log" >&2; echo "fuzz.sh: build failed, see $build/build.log" >&2; exit 1; }

seed() {  # seed TARGET DIR: the repository's inputs for that target
  local t=$1 dir=$2
  case "$t" in
    fuzz_lcp_text) cp "$here"/tests/data/lcp/*.lcp "$dir"/ ;;
    fuzz_contact_json) cp "$here"/tests/data/contact/*.json "$dir"/ ;;
    fuzz_stand_config) cp "$here"/deploy/robots/*.json "$here"/tests/data/*.json "$dir"/ ;;
    fuzz_urdf) cp "$here"/deploy/robots/*.urdf "$here"/tests/data/*.urdf "$dir"/ ;;
    fuzz_cdr) STANCE_FUZZ_WRITE_SEEDS="$dir" "$build/bin/fuzz_cdr" >/dev/null 2>&1 || true ;;
  esac
}
# Inputs that once crashed a target (tests/fuzz/regressions/TARGET/): run
# again on every fuzz run, before any mutation.
regressions() {
  local t=$1 dir=$2
  if [ -d "$here/tests/fuzz/regressions/$t" ]; then cp "$here/tests/fuzz/regressions/$t"/* "$dir"/; fi
}

status=0
mkdir -p "$build/crashes" "$build/logs"
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  if [ ! -d "$corpus" ]; then mkdir -p "$corpus"; seed "$t" "$corpus"; fi
  regressions "$t" "$corpus"
  echo "fuzz.sh: $t for $seconds s ($(ls "$corpus" | wc -l) inputs in the corpus)" >&2
  rc=0
  LSAN_OPTIONS="suppressions=$here/tests/fuzz/lsan.supp:print_suppressions=0" \
  "$build/bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$t-" "$corpus" >"$build/logs/$t.log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/logs/$t.log" | grep -o '[0-9]*$' || echo 0)
  crashes=$(ls "$build/crashes" | grep -c "^$t-" || true)
  printf '{"target": "%s", "seconds": %s, "executions": %s, "corpus": %s, "exit": %s, "crashes": %s}\n' \
    "$t" "$seconds" "${execs:-0}" "$(ls "$corpus" | wc -l)" "$rc" "$crashes"
  if [ "$rc" -ne 0 ] || [ "$crashes" -gt 0 ]; then
    status=1
    grep -m 3 -E "ERROR|SUMMARY|runtime error" "$build/logs/$t.log" >&2 || true
    echo "fuzz.sh: $t: see $build/logs/$t.log and $build/crashes/$t-*" >&2
  fi
done
exit "$status"
