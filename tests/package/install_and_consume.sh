#!/usr/bin/env bash
# The installed package, used as another project would (issue 20):
#   install_and_consume.sh BUILD_DIR SOURCE_DIR
# 1. cmake --install BUILD_DIR into a fresh prefix;
# 2. configure and build tests/package/consumer against it with
#    find_package(stance REQUIRED COMPONENTS contact), and solve a contact
#    problem with it;
# 3. the installed stance-solve and stance-stand run from the prefix alone:
#    stance-stand's default robot comes from PREFIX/share/stance;
# 4. no installed program or library holds the source or build tree's path.
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/stance-package.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }
step() { echo "---- $*"; }

step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
for f in lib/cmake/stance/stanceConfig.cmake lib/cmake/stance/stanceConfigVersion.cmake \
         lib/cmake/stance/stance-contact-targets.cmake include/stance/contact/phase1.hpp \
         include/stance/lcp/lemke.hpp include/stance/core/types.hpp \
         share/stance/qos/stance_profiles.xml share/stance/robots/quadruped.json bin/stance-solve; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
echo "installed: $(find "$prefix" -type f | wc -l) files"

step "consumer project: find_package(stance REQUIRED COMPONENTS contact)"
cmake -S "$src/tests/package/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$work/consumer-configure.log" 2>&1 \
  || { cat "$work/consumer-configure.log"; fail "the consumer does not configure"; }
cmake --build "$work/consumer" -j2 >"$work/consumer-build.log" 2>&1 \
  || { cat "$work/consumer-build.log"; fail "the consumer does not build"; }
"$work/consumer/solve_contact" "$src/tests/data/contact/point_foot_quadruped.json" | tee "$work/solve.out" \
  || fail "the consumer's solve did not succeed"
grep -q "phase1 solved, phase2 solved" "$work/solve.out" || fail "the consumer did not report both phases solved"

step "every installed component loads: find_package(stance REQUIRED) without COMPONENTS"
mkdir -p "$work/all"
cat >"$work/all/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(all LANGUAGES CXX)
find_package(stance REQUIRED)
foreach(t core lcp lcp_text contact contact_json model estimator config sim actuation stand)
  if(NOT TARGET stance::${t})
    message(FATAL_ERROR "no target stance::${t}")
  endif()
endforeach()
if(TARGET stance::bus)
  message(STATUS "with stance::bus and stance::msg")
endif()
message(STATUS "stance ${stance_VERSION}: every component loaded")
CMAKE
cmake -S "$work/all" -B "$work/all/build" -DCMAKE_PREFIX_PATH="$prefix" >"$work/all.log" 2>&1 \
  || { cat "$work/all.log"; fail "find_package(stance) of every component"; }
grep -E "every component loaded|stance::bus" "$work/all.log"

step "a component that is not installed is refused, naming it"
mkdir -p "$work/missing"
cat >"$work/missing/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(missing LANGUAGES CXX)
find_package(stance REQUIRED COMPONENTS no_such_component)
CMAKE
if cmake -S "$work/missing" -B "$work/missing/build" -DCMAKE_PREFIX_PATH="$prefix" >"$work/missing.log" 2>&1; then
  fail "find_package(stance COMPONENTS no_such_component) succeeded"
fi
grep -q "component 'no_such_component' is not installed" "$work/missing.log" \
  || { cat "$work/missing.log"; fail "the error does not name the component"; }

step "installed programs run from the prefix alone"
"$prefix/bin/stance-solve" contact "$src/tests/data/contact/point_foot_quadruped.json" >/dev/null \
  || fail "installed stance-solve"
if [ -x "$prefix/bin/stance-stand" ]; then
  "$prefix/bin/stance-stand" --help >"$work/stand-help.txt"
  grep -qF "$prefix/bin/../share/stance/robots/quadruped.json" "$work/stand-help.txt" \
    || { grep -n "config" "$work/stand-help.txt"; fail "stance-stand's default robot is not $prefix/share/stance's"; }
  (cd "$work" && env -u STANCE_DATA_DIR "$prefix/bin/stance-stand" --duration 1 --quiet >"$work/stand.json" 2>"$work/stand.err") \
    || { cat "$work/stand.err"; fail "installed stance-stand"; }
  grep -q '"verdict": *"stood"' "$work/stand.json" || { head -c 300 "$work/stand.json"; fail "installed stance-stand: not stood"; }
  echo "stance-stand from the prefix: its default robot $prefix/share/stance/robots/quadruped.json, stood 1 s"
fi

step "no source or build tree path in what was installed"
found=$(grep -rlaF -e "$src/" -e "$build/" "$prefix/bin" "$prefix/lib" 2>/dev/null | grep -v "\.cmake$" || true)
[ -z "$found" ] || fail "these installed files name the source or build tree: $found"
echo "ok: the package installs, a consumer builds and solves, the programs find their data"
