#pragma once
// One scratch directory per test program, removed when its tests are done:
//
//   std::filesystem::path temp_dir() { return test::scratch_dir("navmc_my_test"); }
//   [[maybe_unused]] ::testing::Environment* const kCleanup =
//       ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace navmc::test {

/// `<system temp>/<prefix>_<pid>`, created empty on the first call (later calls return it).
inline std::filesystem::path scratch_dir(const std::string& prefix) {
  static const std::filesystem::path d = [&] {
    std::filesystem::path p = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

/// Removes the program's scratch directory after its last test.
class RemoveScratchDir : public ::testing::Environment {
 public:
  explicit RemoveScratchDir(std::filesystem::path (*dir)()) : dir_(dir) {}
  void TearDown() override { std::filesystem::remove_all(dir_()); }

 private:
  std::filesystem::path (*dir_)();
};

}  // namespace navmc::test
