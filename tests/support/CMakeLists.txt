# Test-only helpers: a heap-allocation counter, contact problems with known physics.
add_library(stance_test_alloc STATIC allocation_counter.cpp)
target_include_directories(stance_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_library(stance_test_contact STATIC contact_fixtures.cpp)
target_include_directories(stance_test_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stance_test_contact PUBLIC stance_contact)
