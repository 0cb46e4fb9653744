# Test-only helpers: a heap-allocation counter.
add_library(stance_test_alloc STATIC allocation_counter.cpp)
target_include_directories(stance_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
