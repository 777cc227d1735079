// tests/vision/sequence_test.cpp: image sequences, missing frames, unreadable images.
#include "vision/sequence.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <fstream>

#include "tests/support/test_support.hpp"

namespace beatsim::vision {
namespace {

// "prefix<i>.png" (snprintf: GCC 12 warns falsely on short string concatenations under -O3).
std::string name(const char* prefix, int i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%d.png", prefix, i);
  return buf;
}

void write_png(const std::filesystem::path& p, int value) {
  cv::imwrite(p.string(), cv::Mat(8, 10, CV_8U, cv::Scalar(value)));
}

TEST(Sequence, PrintfPatternFromZeroOrOne) {
  const auto dir = test::scratch_dir("seq_printf");
  for (int i = 1; i <= 3; ++i) write_png(dir / name("f_", i), i);
  const auto files = expand_sequence((dir / "f_%d.png").string());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "f_1.png");
  EXPECT_THROW(expand_sequence((dir / "g_%04d.png").string()), ImageError);
  EXPECT_THROW(expand_sequence((dir / "f_%d_%d.png").string()), ImageError);
}

TEST(Sequence, GlobGapIsAMissingFrameUnlessAllowed) {
  const auto dir = test::scratch_dir("seq_glob");
  for (int i : {1, 2, 3, 5, 10}) write_png(dir / name("img", i), i);
  try {
    expand_sequence((dir / "img*.png").string());
    FAIL();
  } catch (const ImageError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4 is missing"), std::string::npos) << e.what();
  }
  const auto files = expand_sequence((dir / "img*.png").string(), false);
  ASSERT_EQ(files.size(), 5u);
  EXPECT_THROW(expand_sequence((dir / "nothing*.png").string()), ImageError);
}

TEST(Sequence, StereoPairsReadGreyAndUnreadableIsNamed) {
  const auto dir = test::scratch_dir("seq_pair");
  for (int i = 0; i < 2; ++i) {
    write_png(dir / name("l", i), 10 + i);
    write_png(dir / name("r", i), 20 + i);
  }
  StereoSequence seq = StereoSequence::pair((dir / "l%d.png").string(), (dir / "r%d.png").string());
  cv::Mat l, r;
  ASSERT_TRUE(seq.next(l, r));
  EXPECT_EQ(l.at<uchar>(0, 0), 10);
  EXPECT_EQ(r.at<uchar>(0, 0), 20);
  ASSERT_TRUE(seq.next(l, r));
  EXPECT_EQ(seq.frame(), 1);
  EXPECT_FALSE(seq.next(l, r));
  // Left and right sequences of different lengths.
  write_png(dir / "l2.png", 0);
  EXPECT_THROW(StereoSequence::pair((dir / "l%d.png").string(), (dir / "r%d.png").string()), ImageError);
  // Not an image.
  std::ofstream(dir / "junk.png") << "not a png";
  EXPECT_THROW(read_gray((dir / "junk.png").string()), ImageError);
  EXPECT_THROW(StereoSequence::side_by_side((dir / "none.mp4").string()), ImageError);
}

}  // namespace
}  // namespace beatsim::vision
