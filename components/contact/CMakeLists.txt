# Phase I and Phase II: pure math on a self-contained ContactProblem.
add_library(stance_contact
  src/contact_problem.cpp
  src/phase1.cpp
  src/phase2.cpp
  src/qp_form.cpp
)
target_include_directories(stance_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stance_contact PUBLIC stance_lcp stance_core)
