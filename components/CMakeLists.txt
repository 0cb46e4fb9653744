# Each folder is one library (components/<name>/include/stance/<name>/...) or
# one program; docs/architecture.md draws which may use which.
add_subdirectory(core)        # types, clock, arena, vocabulary types, data files
add_subdirectory(lcp)         # Lemke's algorithm
add_subdirectory(contact)     # ContactProblem, Phase I, Phase II
add_subdirectory(model)       # URDF → Simbody model
add_subdirectory(estimator)   # dynamics estimation → ContactProblem
add_subdirectory(config)      # robot config files → RobotSetup
add_subdirectory(synthetic)   # benchmark problem generators
if(STANCE_WITH_REFERENCE)
  add_subdirectory(reference) # Ipopt and ODE reference solvers
endif()
add_subdirectory(actuation)   # torque selection, clamping, safe mode
add_subdirectory(stand)       # in-process closed loop (runs simulator/'s stance_sim), stance-stand
if(STANCE_WITH_DDS)
  add_subdirectory(bus)       # DDS: topic types, participants, node plumbing
  add_subdirectory(nodes)     # one program per controller stage
endif()
add_subdirectory(tools)       # stance-solve, stance-bench, the bus tools
