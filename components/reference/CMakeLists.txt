# Reference QP solvers for the benchmark and the tests: Ipopt (interior point)
# and ODE's Dantzig LCP solver, both from Debian packages, both on
# contact::DenseQp. Not for the tick (they allocate).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)   # coinor-libipopt-dev

find_path(ODELCP_INCLUDE_DIR dart/external/odelcpsolver/lcp.h)  # libdart-external-odelcpsolver-dev
find_library(ODELCP_LIBRARY dart-external-odelcpsolver)
if(NOT ODELCP_INCLUDE_DIR OR NOT ODELCP_LIBRARY)
  message(FATAL_ERROR "ODE's LCP solver not found: apt-get install libdart-external-odelcpsolver-dev")
endif()
add_library(stance_odelcp INTERFACE)
target_include_directories(stance_odelcp SYSTEM INTERFACE ${ODELCP_INCLUDE_DIR})
target_link_libraries(stance_odelcp INTERFACE ${ODELCP_LIBRARY})

add_library(stance_reference
  src/reference_result.cpp
  src/ipopt_qp.cpp
  src/dantzig_qp.cpp
  src/reference_phases.cpp)
target_include_directories(stance_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# stance_contact for DenseQp (qp_form.hpp); the solvers' headers stay private.
target_link_libraries(stance_reference
  PUBLIC stance_core stance_contact
  PRIVATE PkgConfig::IPOPT stance_odelcp)
