# stance_estimator: (q, v) + desired motion → ContactProblem (issue 3).
add_library(stance_estimator
  src/estimator.cpp
  src/desired_motion.cpp
  src/gait.cpp
)
target_include_directories(stance_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the ContactProblem struct of stance_contact is used.
target_link_libraries(stance_estimator PUBLIC stance_model stance_contact stance_core)
