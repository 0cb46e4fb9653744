cmake_minimum_required(VERSION 3.22)
project(stance VERSION 0.1.0 LANGUAGES CXX)

# stance: QP-based inverse-dynamics control with sticking and slipping contacts
# (Zapolsky & Drumwright), as DDS-distributed components. See README.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STANCE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STANCE_BUILD_BENCH "Build stance-bench (needs Ipopt and ODE's LCP solver)" ON)
# libFuzzer targets with ASan + UBSan (clang only; deploy/fuzz.sh).
option(STANCE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, ASan + UBSan)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
if(STANCE_FUZZ)
  # Every library is instrumented for coverage and checked by the sanitizers;
  # vptr checks are off (Fast DDS and Simbody are gcc-built without them).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()
# Every program lands in <build>/bin, where deploy/stance-launch looks for them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Libraries (pure: no DDS, no I/O in the tick) and their programs.
add_subdirectory(components)
add_subdirectory(simulator)

if(STANCE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STANCE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
