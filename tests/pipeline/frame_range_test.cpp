#include "pipeline/io/frame_range.h"

#include <gtest/gtest.h>

#include "decoder/error.h"

namespace ae {
namespace {

TEST(FrameRange, ParsesBothEndsAndOpenEnds) {
  FrameRange r = FrameRange::Parse("10:20");
  EXPECT_EQ(r.begin, 10);
  EXPECT_EQ(r.end, 20);
  EXPECT_EQ(r.size(), 10);
  r = FrameRange::Parse("5:");
  EXPECT_EQ(r.begin, 5);
  EXPECT_EQ(r.end, -1);
  r = FrameRange::Parse(":7");
  EXPECT_EQ(r.begin, 0);
  EXPECT_EQ(r.end, 7);
}

TEST(FrameRange, ResolveClampsOpenEndAndRejectsOutside) {
  EXPECT_EQ(FrameRange::Parse("5:").Resolve(100, "s.npy").end, 100);
  EXPECT_EQ(FrameRange::Parse(":").Resolve(3, "s.npy").size(), 3);
  try {
    FrameRange::Parse("90:120").Resolve(100, "s.npy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kUsage);
    EXPECT_NE(std::string(e.what()).find("s.npy with 100 frames"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FrameRange::Parse("100:").Resolve(100, "s.npy"), Error);
}

TEST(FrameRange, RejectsMalformedText) {
  for (const char* bad : {"", "5", "a:b", "-1:4", "4:4", "6:2", "1:2:3", "1.5:3"}) {
    try {
      FrameRange::Parse(bad);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kUsage);
      EXPECT_NE(std::string(e.what()).find("--frames '" + std::string(bad) + "'"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace ae
