// The words of the widened-search comparison's progress line: a user reading the log of a far start
// learns what the comparison decided whether the widened pose agreed with the accepted one or not.
#include <gtest/gtest.h>

#include "mfcalib/calib/io/progress_text.hpp"

using namespace mfcalib::calib;

TEST(ProgressText, WideSearchKeptFirstSaysWhetherThePosesAgreed) {
  const std::string agreed = describe(progress::WideSearchCompared{4.5e-6, 6.6e-5, false, 0.0, 0.0});
  EXPECT_EQ(agreed, "widened: it ends at the accepted pose (0.000 deg / 0.00 cm apart); the accepted result stands");
  const std::string rival = describe(progress::WideSearchCompared{1.3912, 23.14, true, 0.752, 0.7251});
  EXPECT_EQ(rival,
            "widened: its pose lies 1.391 deg / 23.14 cm from the accepted one and matches 72.5% of the edge points "
            "against 75.2%, not clearly better; the accepted result stands");
}
