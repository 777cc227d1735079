// vision/sequence.hpp
// Image sequences for the trackers: a printf pattern ("left_%04d.png"), a glob ("L*.png"), a video
// file, or one side-by-side stereo video (left half | right half). Frames come out 8-bit grey.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::vision {

// Bad image input: what() names the file (and frame) and the problem.
class ImageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A printf pattern runs from its first existing index (0 or 1) up to the last file; an index
// missing inside that run is an error naming it. A glob is sorted; with `contiguous`, the numbers
// in its names must not skip (a missing frame). Throws ImageError when nothing matches.
std::vector<std::string> expand_sequence(const std::string& pattern, bool contiguous = true);

// 8-bit grey; throws ImageError when the file is missing, unreadable or not an image.
cv::Mat read_gray(const std::string& file);

class StereoSequence {
 public:
  // Two image sequences (pattern or glob each), or two video files.
  static StereoSequence pair(const std::string& left, const std::string& right);
  // One video with the left image in the left half of each frame.
  static StereoSequence side_by_side(const std::string& video);

  // The next stereo frame; false at the end. Throws ImageError on an unreadable frame or a
  // left/right size mismatch.
  bool next(cv::Mat& left, cv::Mat& right);
  int frame() const { return frame_; }  // index of the frame last returned (0-based)
  std::string describe() const;         // what is read, for messages

 private:
  enum class Kind { images, videos, side_by_side } kind_ = Kind::images;
  std::vector<std::string> left_files_, right_files_;
  cv::VideoCapture left_video_, right_video_;
  std::string left_name_, right_name_;
  cv::Mat buffer_;
  int frame_ = -1;
};

}  // namespace beatsim::vision
