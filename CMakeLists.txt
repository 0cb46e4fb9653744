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
# OFF: the pure libraries and stance-solve / stance-stand only (Eigen, Simbody,
# urdfdom); no Fast DDS, fastddsgen or OpenSSL needed.
option(STANCE_WITH_DDS "Build the bus, the node programs and the simulator process (Fast DDS)" ON)
# The reference solvers (Ipopt, ODE's Dantzig LCP): stance-bench, stance-paper,
# stance-phase1 --solver ipopt, and their tests.
option(STANCE_WITH_REFERENCE "Build the Ipopt and ODE reference solvers and what uses them" ON)
option(STANCE_BUILD_BENCH "Build stance-bench (needs STANCE_WITH_REFERENCE)" ON)
# libFuzzer targets with ASan + UBSan (clang only; deploy/fuzz.sh).
option(STANCE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, ASan + UBSan)" OFF)
# Sanitizers on stance's own targets (deploy/sanitize.sh): a comma list for
# -fsanitize=, "address,undefined" or "thread" (or one of address, undefined).
# The Debian libraries (Fast DDS, Simbody, urdfdom, libstdc++) stay
# uninstrumented; tests/sanitizers/ has the suppressions for them.
set(STANCE_SANITIZE "" CACHE STRING "Sanitizers for stance's targets: address,undefined or thread (empty: none)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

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
# The build tree has an installed prefix's layout for the data files (bin/
# beside share/stance/, core/data_files.hpp): links to deploy/qos and deploy/robots.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/stance)
foreach(data qos robots)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/deploy/${data} ${CMAKE_BINARY_DIR}/share/stance/${data} SYMBOLIC)
endforeach()

# stance_library(TARGET COMPONENT [INCLUDE_DIR dir] [SYSTEM]): a library of the installed
# package. Alias and exported name stance::COMPONENT (find_package(stance
# COMPONENTS ...), docs/architecture.md); headers from its include/ folder; the
# targets of one component go to the export set stance-COMPONENT-targets.
function(stance_library target component)
  cmake_parse_arguments(ARG "SYSTEM" "INCLUDE_DIR" "" ${ARGN})
  if(NOT ARG_INCLUDE_DIR)
    set(ARG_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  get_target_property(type ${target} TYPE)
  set(scope PUBLIC)
  if(type STREQUAL "INTERFACE_LIBRARY")
    set(scope INTERFACE)
  endif()
  set(system "")
  if(ARG_SYSTEM)
    set(system SYSTEM)  # generated code: its warnings are not ours
  endif()
  target_include_directories(${target} ${system} ${scope}
    $<BUILD_INTERFACE:${ARG_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  string(REGEX REPLACE "^stance_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  add_library(stance::${export_name} ALIAS ${target})
  install(TARGETS ${target} EXPORT stance-${component}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${ARG_INCLUDE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
  get_property(components GLOBAL PROPERTY STANCE_COMPONENTS)
  if(NOT component IN_LIST components)
    set_property(GLOBAL APPEND PROPERTY STANCE_COMPONENTS ${component})
  endif()
endfunction()

# Libraries (pure: no DDS, no I/O in the tick) and their programs.
add_subdirectory(components)
add_subdirectory(simulator)

# The installed package: stanceConfig.cmake, its version file, one targets
# file per component; the data files to share/stance.
get_property(STANCE_INSTALLED_COMPONENTS GLOBAL PROPERTY STANCE_COMPONENTS)
foreach(component IN LISTS STANCE_INSTALLED_COMPONENTS)
  install(EXPORT stance-${component}-targets NAMESPACE stance::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stance)
endforeach()
configure_package_config_file(components/stanceConfig.cmake.in
  ${CMAKE_BINARY_DIR}/stanceConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stance)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/stanceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/stanceConfig.cmake ${CMAKE_BINARY_DIR}/stanceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stance)
install(DIRECTORY deploy/qos deploy/robots DESTINATION ${CMAKE_INSTALL_DATADIR}/stance)

if(STANCE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STANCE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
