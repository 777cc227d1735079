// tests/vision/rig_test.cpp: the rig file contract (vision/rig.hpp).
#include "vision/rig.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"
#include "tests/vision/test_rigs.hpp"

namespace beatsim::vision {
namespace {

StereoRig sample_rig() { return test_render::distorted_rig(); }

std::string write_text(const std::string& name, const std::string& text) {
  const auto path = test::scratch_dir("rig_" + name) / "rig.yaml";
  std::ofstream(path) << text;
  return path.string();
}

std::string rig_text() {
  const auto path = test::scratch_dir("rig_text") / "rig.yaml";
  write_rig(sample_rig(), path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Rig, RoundTripsEveryValue) {
  const auto path = test::scratch_dir("rig_roundtrip") / "rig.yaml";
  const StereoRig a = sample_rig();
  write_rig(a, path);
  const StereoRig b = read_rig(path);
  EXPECT_EQ(b.image_width, 640);
  EXPECT_EQ(b.image_height, 480);
  EXPECT_EQ(a.left.K, b.left.K);
  EXPECT_EQ(a.right.K, b.right.K);
  EXPECT_EQ(a.left.D, b.left.D);
  EXPECT_EQ(a.right.D, b.right.D);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.T, b.T);
  EXPECT_EQ(a.R_wl, b.R_wl);
  EXPECT_EQ(a.t_wl, b.t_wl);
}

void expect_rig_error(const std::string& text, const std::string& needle) {
  const std::string file = write_text("bad", text);
  try {
    read_rig(file);
    ADD_FAILURE() << "no error for: " << needle;
  } catch (const RigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_NE(what.find(file), std::string::npos) << what;
  }
}

// Replaces the block of one key (its line and the indented lines after it) with `replacement`.
std::string replace_key(const std::string& text, const std::string& key, const std::string& replacement) {
  const size_t start = text.find("\n" + key + ":");
  if (start == std::string::npos) return text;
  size_t end = text.find('\n', start + 1);
  while (end != std::string::npos && text.compare(end, 4, "\n   ") == 0) end = text.find('\n', end + 1);
  const std::string tail = end == std::string::npos ? std::string() : text.substr(end);
  return text.substr(0, start) + (replacement.empty() ? std::string() : "\n" + replacement) + tail;
}

TEST(Rig, NamesAMissingKey) {
  expect_rig_error(replace_key(rig_text(), "T", ""), "'T': is missing");
  expect_rig_error(replace_key(rig_text(), "image_height", ""), "'image_height': is missing");
}

TEST(Rig, NamesAnExtraKey) { expect_rig_error(rig_text() + "baseline: 60\n", "'baseline': unknown key"); }

TEST(Rig, NamesABadShape) {
  expect_rig_error(
      replace_key(
          rig_text(), "D1",
          "D1: !!opencv-matrix\n   rows: 1\n   cols: 6\n   dt: d\n   data: [ 0., 0., 0., 0., 0., 0. ]"),
      "'D1': has 6 coefficients");  // OpenCV's models have 4, 5, 8, 12 or 14
  expect_rig_error(replace_key(rig_text(), "D2",
                               "D2: !!opencv-matrix\n   rows: 2\n   cols: 4\n   dt: d\n   data: [ 0., 0., "
                               "0., 0., 0., 0., 0., 0. ]"),
                   "'D2': must be a 1xN or Nx1 matrix");
  expect_rig_error(replace_key(rig_text(), "K2", "K2: 3"), "'K2': must be an OpenCV matrix");
  expect_rig_error(replace_key(rig_text(), "image_width", "image_width: 640.5"),
                   "'image_width': must be an integer");
}

TEST(Rig, NamesANonRotation) {
  expect_rig_error(replace_key(rig_text(), "R",
                               "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                               "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., -1. ]"),
                   "'R': is not a rotation (det");
  expect_rig_error(replace_key(rig_text(), "R_wl",
                               "R_wl: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                               "   data: [ 1.1, 0., 0., 0., 1., 0., 0., 0., 1. ]"),
                   "'R_wl': is not a rotation");
}

TEST(Rig, NamesANonPositiveFocalLength) {
  expect_rig_error(replace_key(rig_text(), "K1",
                               "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                               "   data: [ -800., 0., 320., 0., 800., 240., 0., 0., 1. ]"),
                   "'K1': focal lengths fx, fy must be positive");
}

TEST(Rig, NamesANonFiniteValue) {
  StereoRig rig = sample_rig();
  rig.T(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_rig(rig, "mem"), RigError);
  rig = sample_rig();
  rig.right.D(0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate_rig(rig, "mem"), RigError);
  expect_rig_error(
      replace_key(rig_text(), "t_wl",
                  "t_wl: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., .nan, 0. ]"),
      "'t_wl': has a non-finite entry");
}

TEST(Rig, NamesAMissingOrGarbledFile) {
  EXPECT_THROW(read_rig("/nonexistent/rig.yaml"), RigError);
  expect_rig_error("%YAML:1.0\n---\nK1: [ [ [\n", "rig.yaml");
}

}  // namespace
}  // namespace beatsim::vision
