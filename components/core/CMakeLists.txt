# stance_core: Eigen types, clock, arena, order statistics, the vocabulary
# types every layer shares (RobotState, MotionCommand), and where the data
# files are (data_files.hpp).
add_library(stance_core src/data_files.cpp)
stance_library(stance_core core)
target_link_libraries(stance_core PUBLIC Eigen3::Eigen)
target_compile_definitions(stance_core PRIVATE
  STANCE_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/stance")

# Heap-allocation counter for test and benchmark executables only: it replaces
# operator new and interposes malloc in whatever binary links it.
add_library(stance_allocation_counter STATIC src/allocation_counter.cpp)
target_include_directories(stance_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_allocation_counter PUBLIC stance_core)
