find_package(GTest REQUIRED)
include(GoogleTest)

# stance_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary, discovered by ctest.
# stance_add_test(NAME SOURCES ... LIBS ... [SERIAL] [RETRY]): SERIAL for tests
# that measure timing on the bus, which other tests running beside them
# disturb; RETRY (label "retry") for the timing-sensitive failover ones that
# deploy/run-tests.sh gives a second attempt (docs/benchmarks.md, "Flaky tests").
#
# Every such binary is a dependency of the target stance-unit-tests (what
# deploy/sanitize.sh builds: the unit tests without the programs of the
# launched sets).
add_custom_target(stance-unit-tests)
function(stance_add_test name)
  cmake_parse_arguments(ARG "SERIAL;RETRY" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  add_dependencies(stance-unit-tests ${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set(properties TIMEOUT 300)
  if(ARG_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  if(ARG_RETRY)
    list(APPEND properties LABELS retry)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

add_subdirectory(support)
add_subdirectory(lcp)
add_subdirectory(contact)
add_subdirectory(tools)
add_subdirectory(model)
add_subdirectory(estimator)
add_subdirectory(config)
add_subdirectory(sim)
add_subdirectory(synthetic)
if(STANCE_WITH_REFERENCE)
  add_subdirectory(reference)
endif()
add_subdirectory(stand)
add_subdirectory(actuation)
add_subdirectory(package)       # the installed package, used by another project
add_subdirectory(architecture)  # which library may link which (docs/architecture.md)
if(STANCE_WITH_DDS)
  add_subdirectory(interop)
  add_subdirectory(sim_node)
  add_subdirectory(bus)
  add_subdirectory(nodes)
  add_subdirectory(integration)
  add_subdirectory(docs)          # the docs' command blocks, run
endif()
