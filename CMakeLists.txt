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
# Sanitizers on stance's own targets (deploy/sanitize.sh): a comma list for
# -fsanitize=, "address,undefined" or "thread" (or one of address, undefined).
# The Debian libraries (Fast DDS, Simbody, urdfdom, libstdc++) stay
# uninstrumented; tests/sanitizers/ has the suppressions for them.
set(STANCE_SANITIZE "" CACHE STRING "Sanitizers for stance's targets: address,undefined or thread (empty: none)")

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
if(STANCE_SANITIZE)
  if(STANCE_FUZZ)
    message(FATAL_ERROR "STANCE_SANITIZE and STANCE_FUZZ are separate build trees (the fuzz one has ASan + UBSan already)")
  endif()
  string(REPLACE "," ";" sanitizers "${STANCE_SANITIZE}")
  foreach(s IN LISTS sanitizers)
    if(NOT s MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "STANCE_SANITIZE: '${s}' is not one of address, undefined, thread")
    endif()
  endforeach()
  if("thread" IN_LIST sanitizers AND "address" IN_LIST sanitizers)
    message(FATAL_ERROR "STANCE_SANITIZE: thread and address cannot be combined")
  endif()
  # -fno-sanitize-recover: an undefined-behaviour report ends the test (fails it).
  # Debug info comes from the build type (deploy/sanitize.sh: -O1 -g1, line tables).
  add_compile_options(-fsanitize=${STANCE_SANITIZE} -fno-omit-frame-pointer)
  if("undefined" IN_LIST sanitizers)
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_link_options(-fsanitize=${STANCE_SANITIZE})
  message(STATUS "stance: sanitizers ${STANCE_SANITIZE} on stance's own targets")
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
