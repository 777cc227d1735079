// vision/sequence.cpp
#include "vision/sequence.hpp"

#include <glob.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace beatsim::vision {
namespace {

// The one "%d" / "%0Nd" of a printf pattern: position and length of the spec, zero pad, width.
// (Parsed by hand: no user-controlled printf format, and GCC 12 warns falsely on std::regex.)
struct IndexSpec {
  size_t pos = std::string::npos, len = 0, width = 0;
  bool zero = false;
};
IndexSpec find_index_spec(const std::string& p) {
  for (size_t i = p.find('%'); i != std::string::npos; i = p.find('%', i + 1)) {
    size_t j = i + 1;
    IndexSpec s;
    if (j < p.size() && p[j] == '0') s.zero = true, ++j;
    while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j])))
      s.width = s.width * 10 + static_cast<size_t>(p[j++] - '0');
    if (j < p.size() && p[j] == 'd') {
      s.pos = i;
      s.len = j + 1 - i;
      return s;
    }
  }
  return {};
}

bool is_printf_pattern(const std::string& p) { return find_index_spec(p).pos != std::string::npos; }

std::string format_index(const std::string& pattern, int i) {
  const IndexSpec s = find_index_spec(pattern);
  if (s.pos == std::string::npos) return pattern;
  std::string num = std::to_string(i);
  if (num.size() < s.width) num.insert(0, s.width - num.size(), s.zero ? '0' : ' ');
  return pattern.substr(0, s.pos) + num + pattern.substr(s.pos + s.len);
}

bool is_video(const std::string& name) {
  std::string ext = std::filesystem::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* v : {".mp4", ".avi", ".mov", ".mkv", ".m4v", ".webm"})
    if (ext == v) return true;
  return false;
}

// The last run of digits in the file name, or -1.
long trailing_number(const std::string& file) {
  const std::string name = std::filesystem::path(file).filename().string();
  size_t end = name.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
  if (end == 0) return -1;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  return std::stol(name.substr(begin, std::min<size_t>(end - begin, 15)));
}

void to_gray(const cv::Mat& in, cv::Mat& out) {
  if (in.channels() == 1)
    in.copyTo(out);
  else if (in.channels() == 3)
    cv::cvtColor(in, out, cv::COLOR_BGR2GRAY);
  else
    cv::cvtColor(in, out, cv::COLOR_BGRA2GRAY);
  if (out.depth() != CV_8U) out.convertTo(out, CV_8U);
}

}  // namespace

std::vector<std::string> expand_sequence(const std::string& pattern, bool contiguous) {
  std::vector<std::string> files;
  if (is_printf_pattern(pattern)) {
    if (std::count(pattern.begin(), pattern.end(), '%') != 1)
      throw ImageError(pattern + ": a printf pattern must hold exactly one %d (e.g. left_%04d.png)");
    int first = -1;
    for (int i : {0, 1})
      if (std::filesystem::exists(format_index(pattern, i))) {
        first = i;
        break;
      }
    if (first < 0) throw ImageError(pattern + ": no file for index 0 or 1");
    int i = first;
    while (std::filesystem::exists(format_index(pattern, i))) files.push_back(format_index(pattern, i++));
    // A missing frame: a gap followed by more files within the next 100 indices.
    for (int j = i + 1; j < i + 100; ++j)
      if (std::filesystem::exists(format_index(pattern, j)))
        throw ImageError(pattern + ": frame " + std::to_string(i) + " (" + format_index(pattern, i) +
                         ") is missing but later frames exist");
    return files;
  }
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  if (rc == 0)
    for (size_t k = 0; k < g.gl_pathc; ++k) files.emplace_back(g.gl_pathv[k]);
  ::globfree(&g);
  if (files.empty()) {
    if (std::filesystem::is_regular_file(pattern)) return {pattern};
    throw ImageError(pattern + ": no file matches");
  }
  std::sort(files.begin(), files.end());
  if (contiguous && files.size() > 1) {
    std::vector<long> nums;
    for (const auto& f : files) nums.push_back(trailing_number(f));
    if (std::all_of(nums.begin(), nums.end(), [](long n) { return n >= 0; })) {
      std::vector<size_t> order(files.size());
      for (size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return nums[a] < nums[b]; });
      std::vector<std::string> sorted;
      for (size_t k = 0; k < order.size(); ++k) {
        if (k > 0 && nums[order[k]] != nums[order[k - 1]] + 1)
          throw ImageError(pattern + ": frame " + std::to_string(nums[order[k - 1]] + 1) +
                           " is missing (after " + files[order[k - 1]] + ")");
        sorted.push_back(files[order[k]]);
      }
      files = sorted;
    }
  }
  return files;
}

cv::Mat read_gray(const std::string& file) {
  if (!std::filesystem::is_regular_file(file)) throw ImageError(file + ": image file does not exist");
  cv::Mat img;
  try {
    img = cv::imread(file, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw ImageError(file + ": cannot decode the image: " + e.what());
  }
  if (img.empty()) throw ImageError(file + ": cannot read the image (unreadable, truncated or not an image)");
  return img;
}

StereoSequence StereoSequence::pair(const std::string& left, const std::string& right) {
  StereoSequence s;
  s.left_name_ = left;
  s.right_name_ = right;
  if (is_video(left) || is_video(right)) {
    s.kind_ = Kind::videos;
    if (!s.left_video_.open(left)) throw ImageError(left + ": cannot open the video");
    if (!s.right_video_.open(right)) throw ImageError(right + ": cannot open the video");
    return s;
  }
  s.left_files_ = expand_sequence(left);
  s.right_files_ = expand_sequence(right);
  if (s.left_files_.size() != s.right_files_.size())
    throw ImageError(left + " has " + std::to_string(s.left_files_.size()) + " frames but " + right +
                     " has " + std::to_string(s.right_files_.size()));
  return s;
}

StereoSequence StereoSequence::side_by_side(const std::string& video) {
  StereoSequence s;
  s.kind_ = Kind::side_by_side;
  s.left_name_ = video;
  if (!std::filesystem::is_regular_file(video)) throw ImageError(video + ": video file does not exist");
  if (!s.left_video_.open(video)) throw ImageError(video + ": cannot open the video");
  return s;
}

std::string StereoSequence::describe() const {
  return kind_ == Kind::side_by_side ? left_name_ + " (side by side)" : left_name_ + " | " + right_name_;
}

bool StereoSequence::next(cv::Mat& left, cv::Mat& right) {
  const int i = frame_ + 1;
  switch (kind_) {
    case Kind::images: {
      if (static_cast<size_t>(i) >= left_files_.size()) return false;
      left = read_gray(left_files_[static_cast<size_t>(i)]);
      right = read_gray(right_files_[static_cast<size_t>(i)]);
      break;
    }
    case Kind::videos: {
      cv::Mat a, b;
      const bool ga = left_video_.read(a), gb = right_video_.read(b);
      if (!ga && !gb) return false;
      if (ga != gb)
        throw ImageError(describe() + ": one video ended at frame " + std::to_string(i) +
                         ", the other did not");
      to_gray(a, left);
      to_gray(b, right);
      break;
    }
    case Kind::side_by_side: {
      if (!left_video_.read(buffer_)) return false;
      if (buffer_.cols % 2 != 0)
        throw ImageError(left_name_ + ": side-by-side frame width " + std::to_string(buffer_.cols) +
                         " is odd");
      const int half = buffer_.cols / 2;
      to_gray(buffer_(cv::Rect(0, 0, half, buffer_.rows)), left);
      to_gray(buffer_(cv::Rect(half, 0, half, buffer_.rows)), right);
      break;
    }
  }
  if (left.size() != right.size())
    throw ImageError(describe() + ": frame " + std::to_string(i) + ": left and right sizes differ");
  frame_ = i;
  return true;
}

}  // namespace beatsim::vision
