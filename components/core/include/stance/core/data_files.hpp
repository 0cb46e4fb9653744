// Where a program finds stance's data files: the default QoS profiles
// (qos/stance_profiles.xml) and robot configs (robots/quadruped.json).
//
// The build tree and an installed prefix have the same layout, bin/ beside
// share/stance/ (in the build tree share/stance/qos and share/stance/robots
// link to deploy/qos and deploy/robots), so a program finds the files from its
// own path and no source-tree path is compiled into it.
#pragma once

#include <string>

namespace stance {

/// The folder holding qos/ and robots/, the first of:
///  1. $STANCE_DATA_DIR, when set and not empty;
///  2. <folder of the running program>/../share/stance, when it exists;
///  3. the install prefix's share/stance (CMAKE_INSTALL_FULL_DATADIR/stance),
///     for programs of other projects that link an installed stance.
std::string DataDir();

/// DataDir() + "/" + relative, e.g. DataFile("robots/quadruped.json").
std::string DataFile(const std::string& relative);

}  // namespace stance
