// ctest runs every test in a process of its own, two at a time; tests that
// write fixed names under the temporary folder read each other's files (a
// manifest test once parsed its neighbour's valid bad.yaml instead of its own
// alias bomb). Each test process works in a TMPDIR of its own: removed after a
// passing run, kept and named after a failing one.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>

namespace {

class PrivateTmpdir : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    dir_ = std::filesystem::path(base && *base ? base : "/tmp") / ("advpr-test-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    ::setenv("TMPDIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) {
      std::cerr << "this test's scratch files are kept in " << dir_ << "\n";
      return;
    }
    std::error_code ignored;  // a file still mapped or open is no reason to fail a passing run
    std::filesystem::remove_all(dir_, ignored);
  }

 private:
  std::filesystem::path dir_;
};

[[maybe_unused]] ::testing::Environment* const kRegistered = ::testing::AddGlobalTestEnvironment(new PrivateTmpdir);

}  // namespace
