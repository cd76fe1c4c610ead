// The tests' main removes the folders each test process leaves under the system temp dir
// (support/test_main.cpp): exactly those named mfcalib_..._<its pid>[_...], nothing else.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/process_temp.hpp"

namespace fs = std::filesystem;

TEST(TempCleanup, RemovesThisProcessesFoldersAndNoOthers) {
  const std::string pid = std::to_string(::getpid());
  const fs::path tmp = fs::temp_directory_path();
  const fs::path mine[] = {tmp / ("mfcalib_cleanup_" + pid), tmp / ("mfcalib_cleanup_" + pid + "_case")};
  // Another process's id that contains ours, ours as part of a longer number, not ours at all.
  const fs::path others[] = {tmp / ("mfcalib_cleanup_1" + pid), tmp / ("mfcalib_cleanup_" + pid + "7"),
                             tmp / ("other_cleanup_" + pid)};
  for (const fs::path& d : mine) {
    fs::create_directories(d / "inner");
    std::ofstream(d / "inner" / "file.txt") << "x";
  }
  for (const fs::path& d : others) fs::create_directories(d);
  mfcalib::test::removeThisProcessTempDirs();
  for (const fs::path& d : mine) EXPECT_FALSE(fs::exists(d)) << d;
  for (const fs::path& d : others) {
    EXPECT_TRUE(fs::exists(d)) << d;
    fs::remove_all(d);
  }
}
