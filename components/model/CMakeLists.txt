# stance_model: URDF (urdfdom) → floating-base Simbody model (issue 3).
find_package(Simbody REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# TinyXML (v1): urdfdom's own XML parser (liburdfdom-dev depends on it), for the SRDF.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)

add_library(stance_model
  src/robot_description.cpp
  src/inertia.cpp
  src/srdf.cpp
  src/simbody_builder.cpp
  src/model.cpp
)
stance_library(stance_model model)
target_link_libraries(stance_model
  PUBLIC stance_core SimTKsimbody SimTKmath SimTKcommon
  PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML
)
