# Each folder is one library (components/<name>/include/stance/<name>/...) or one program.
add_subdirectory(core)        # types, clock, arena, allocation counter
add_subdirectory(lcp)         # Lemke's algorithm
add_subdirectory(contact)     # ContactProblem, Phase I, Phase II
add_subdirectory(model)       # URDF → Simbody model
add_subdirectory(estimator)   # dynamics estimation → ContactProblem
add_subdirectory(synthetic)   # benchmark problem generators
add_subdirectory(reference)   # Ipopt and ODE reference solvers
add_subdirectory(stand)       # in-process closed loop, stance-stand
add_subdirectory(actuation)   # torque selection, clamping, safe mode
add_subdirectory(bus)         # DDS: topic types, participants, node plumbing
add_subdirectory(nodes)       # one program per controller stage
add_subdirectory(tools)       # stance-solve, stance-bench
