#pragma once
// A temporary folder per test (removed afterwards), a file writer, and the check every reader's
// malformed-input test makes: exactly one mfcalib::Error, on one line, naming the file and the problem.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mfcalib/core/error.hpp"

namespace mfcalib::test {

class TempDirTest : public ::testing::Test {
 protected:
  /// `prefix` names the folder, e.g. "camera_io": /tmp/mfcalib_camera_io_<pid>_<test>.
  explicit TempDirTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("mfcalib_" + prefix_ + "_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  /// `read(file)` must throw one mfcalib::Error that names the file and contains `problem`.
  template <typename ReadFn>
  static void expectOneLineError(const std::filesystem::path& file, const std::string& problem, ReadFn read) {
    try {
      read(file);
      ADD_FAILURE() << file << ": no error, expected '" << problem << "'";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << "expected '" << problem << "' in: " << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << "more than one line: " << what;
    }
  }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace mfcalib::test
