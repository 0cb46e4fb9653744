find_package(GTest REQUIRED)
include(GoogleTest)

# stance_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary, discovered by ctest.
function(stance_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(support)
add_subdirectory(lcp)
add_subdirectory(contact)
add_subdirectory(tools)

add_subdirectory(model)
add_subdirectory(estimator)
add_subdirectory(sim)
add_subdirectory(synthetic)
add_subdirectory(reference)
add_subdirectory(stand)
