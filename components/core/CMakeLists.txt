add_library(stance_core INTERFACE)
target_include_directories(stance_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_core INTERFACE Eigen3::Eigen)

# Heap-allocation counter for test and benchmark executables only: it replaces
# operator new and interposes malloc in whatever binary links it.
add_library(stance_allocation_counter STATIC src/allocation_counter.cpp)
target_include_directories(stance_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
