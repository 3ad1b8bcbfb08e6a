#pragma once
// One scratch directory per test program, removed when its tests are done:
//
//   std::filesystem::path temp_dir() { return test::scratch_dir("navmc_my_test"); }
//   [[maybe_unused]] ::testing::Environment* const kCleanup =
//       ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));
//
// or one directory per test, removed with the object: `test::TestDir d("navmc_my_test");`.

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

/// `<system temp>/<prefix>_<suite>_<test>_<pid>` for the running test, created empty and
/// removed with the object.
class TestDir {
 public:
  explicit TestDir(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string test = info ? std::string(info->test_suite_name()) + "_" + info->name() : "none";
    path_ = std::filesystem::temp_directory_path() / (prefix + "_" + test + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TestDir() { std::filesystem::remove_all(path_); }
  TestDir(const TestDir&) = delete;
  TestDir& operator=(const TestDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace navmc::test
