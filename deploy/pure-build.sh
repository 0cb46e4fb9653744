#!/usr/bin/env bash
# The pure libraries without DDS (issue 20): configures a tree with
# STANCE_WITH_DDS=OFF and STANCE_WITH_REFERENCE=OFF and Fast DDS hidden from
# CMake (a find_package of fastrtps, fastcdr or OpenSSL fails the configure),
# builds it, runs its tests, and checks that no program of it links Fast DDS.
#   deploy/pure-build.sh [BUILD_DIR]     (default <repo>/build-pure)
# Prints one JSON line at the end; exit 0 only when all of it passed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
case "${1:-}" in
  -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  -*) echo "pure-build.sh: unknown option $1 (usage: deploy/pure-build.sh [BUILD_DIR])" >&2; exit 2 ;;
esac
build=${1:-$here/build-pure}
log() { echo "pure-build.sh: $*" >&2; }
mkdir -p "$build"
start=$(date +%s)
log "configuring $build (STANCE_WITH_DDS=OFF, STANCE_WITH_REFERENCE=OFF, Fast DDS disabled in find_package)"
# CMAKE_DISABLE_FIND_PACKAGE_<P>: find_package(P) finds nothing, and a
# REQUIRED one stops the configure, so any use of Fast DDS would show.
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DSTANCE_WITH_DDS=OFF -DSTANCE_WITH_REFERENCE=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_fastrtps=ON -DCMAKE_DISABLE_FIND_PACKAGE_fastcdr=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_OpenSSL=ON -DCMAKE_DISABLE_FIND_PACKAGE_CycloneDDS=ON >"$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; log "configure failed"; exit 1; }
cmake --build "$build" -j"$(nproc)"
built=$(date +%s)
rc=0
(cd "$build" && ctest --output-on-failure --timeout 900 -j"$(nproc)") || rc=$?
linked=""
for exe in "$build"/bin/*; do
  [ -x "$exe" ] && [ -f "$exe" ] || continue
  if ldd "$exe" 2>/dev/null | grep -qE "libfastrtps|libfastcdr|libssl|libcrypto"; then
    linked="$linked $(basename "$exe")"
  fi
done
if [ -n "$linked" ]; then
  log "these programs link Fast DDS or OpenSSL:$linked"
  rc=1
fi
programs=$(find "$build/bin" -maxdepth 1 -type f -executable | wc -l)
printf '{"build_dir": "%s", "programs": %d, "linking_fastdds": "%s", "build_seconds": %d, "test_seconds": %d, "passed": %s}\n' \
  "$build" "$programs" "${linked# }" $((built - start)) $(($(date +%s) - built)) "$([ $rc = 0 ] && echo true || echo false)"
exit "$rc"
