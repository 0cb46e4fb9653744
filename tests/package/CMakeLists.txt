# The installed CMake package, consumed by another project (issue 20, item 1).
# It installs this build tree into a temporary prefix: build everything first.
add_test(NAME package.install_and_consume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.install_and_consume PROPERTIES TIMEOUT 600 LABELS package)
