// The shared data beside the checkout (../shared, read-only): where a
// dataset is, and a fixture that skips its tests where it is not there.
#ifndef PGLOC_TESTS_SUPPORT_SHARED_DATA_H_
#define PGLOC_TESTS_SUPPORT_SHARED_DATA_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>

namespace pgloc {
namespace testutil {

// The shared dataset `name`: ../shared/datasets/<name> (PGLOC_SHARED_DIR is
// set for every test executable).
inline std::string SharedDataset(const std::string& name) {
  return std::string(PGLOC_SHARED_DIR) + "/datasets/" + name;
}

// A fixture for tests on a folder of shared data: dir_ is that folder; a
// test is skipped, naming the folder, where it is not there.
class SharedDatasetTest : public ::testing::Test {
 protected:
  explicit SharedDatasetTest(std::string dir) : dir_(std::move(dir)) {}
  void SetUp() override {
    if (!std::filesystem::is_directory(dir_))
      GTEST_SKIP() << "shared dataset not found: " << dir_;
  }
  const std::string dir_;
};

}  // namespace testutil
}  // namespace pgloc

#endif  // PGLOC_TESTS_SUPPORT_SHARED_DATA_H_
