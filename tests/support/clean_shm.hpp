// A GoogleTest environment that removes Fast DDS leftovers from /dev/shm
// before and after a DDS test binary, through deploy/clean-shm.sh: only files
// no process uses go, so DDS tests running beside this one (ctest -j) keep
// theirs. Link stance_test_shm; add it with
//   const auto* const kShm = ::testing::AddGlobalTestEnvironment(new stance::testing::ShmCleanup);
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>

namespace stance::testing {

inline void CleanFastDdsShm() {
  [[maybe_unused]] const int rc =
      std::system("bash " STANCE_SOURCE_DIR "/deploy/clean-shm.sh --quiet");
}

class ShmCleanup : public ::testing::Environment {
 public:
  void SetUp() override { CleanFastDdsShm(); }
  void TearDown() override { CleanFastDdsShm(); }
};

}  // namespace stance::testing
