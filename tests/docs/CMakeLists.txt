# The docs' command blocks, run against this build (tests/docs/check_docs.py):
# every block that starts with one of our programs is marked, and the marked
# ones hold (exit code, files made, --help flags of a synopsis). It starts
# sets: label integration, one at a time (domain offset 8).
add_test(NAME docs.commands
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py --source ${PROJECT_SOURCE_DIR}
                 --build ${PROJECT_BINARY_DIR} --domain-offset 8)
set_tests_properties(docs.commands PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS "docs;integration")
