add_library(stance_core INTERFACE)
target_include_directories(stance_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_core INTERFACE Eigen3::Eigen)
