# stance_estimator: (q, v) + desired motion → ContactProblem (issue 3).
add_library(stance_estimator
  src/estimator.cpp
  src/desired_motion.cpp
  src/gait.cpp
)
stance_library(stance_estimator estimator)
# Only the ContactProblem struct of stance_contact is used.
target_link_libraries(stance_estimator PUBLIC stance_model stance_contact stance_core)
