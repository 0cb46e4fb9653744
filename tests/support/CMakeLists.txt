# Test-only helpers: contact problems with known physics.
# (The heap-allocation counter is stance_allocation_counter in components/core.)

add_library(stance_test_contact STATIC contact_fixtures.cpp)
target_include_directories(stance_test_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stance_test_contact PUBLIC stance_contact)

add_library(stance_test_robots INTERFACE)
target_include_directories(stance_test_robots INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stance_test_robots INTERFACE stance_model)
target_compile_definitions(stance_test_robots INTERFACE STANCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Fast DDS /dev/shm leftovers cleaned around DDS test binaries (clean_shm.hpp).
add_library(stance_test_shm INTERFACE)
target_include_directories(stance_test_shm INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(stance_test_shm INTERFACE STANCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Running our programs from CLI tests (run_program.hpp).
add_library(stance_test_programs INTERFACE)
target_include_directories(stance_test_programs INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
