# Phase I and Phase II: pure math on a self-contained ContactProblem.
add_library(stance_contact
  src/contact_problem.cpp
  src/phase_status.cpp
  src/phase1.cpp
  src/phase2.cpp
  src/qp_form.cpp
)
stance_library(stance_contact contact)
target_link_libraries(stance_contact PUBLIC stance_lcp stance_core)

# JSON form of problems and results (for stance-solve and the tests; not the tick).
add_library(stance_contact_json src/contact_json.cpp)
stance_library(stance_contact_json contact)
target_link_libraries(stance_contact_json PUBLIC stance_contact nlohmann_json::nlohmann_json)
