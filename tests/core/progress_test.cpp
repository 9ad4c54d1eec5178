#include "bml/core/progress.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

TEST(Progress, PlainLinesWhenNotATty) {
  setenv("BML_PROGRESS_INTERVAL", "0", 1);
  testing::internal::CaptureStderr();
  {
    bml::Progress p("frames", 4, "frames");
    for (int i = 0; i < 4; ++i) p.advance();
    p.status("loss 0.5");
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("frames: 4/4 frames (100%)"), std::string::npos) << out;
  EXPECT_NE(out.find("loss 0.5"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos);
  EXPECT_NE(out.find("ETA"), std::string::npos) << out;
}
