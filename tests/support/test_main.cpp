// The tests' main: GoogleTest's, then this process's temporary folders removed. Tests make their
// folders under the system temp dir with the process id in the name (mfcalib_<what>_<pid>...), so
// that parallel runs stay apart; ctest runs every test in a process of its own, and folders left
// behind by each added up to gigabytes a day. MFCALIB_KEEP_TEST_DIRS=1 keeps them (to look at a
// failure's data).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "support/process_temp.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  const char* keep = std::getenv("MFCALIB_KEEP_TEST_DIRS");
  if (!(keep && *keep && std::string(keep) != "0")) mfcalib::test::removeThisProcessTempDirs();
  return rc;
}
