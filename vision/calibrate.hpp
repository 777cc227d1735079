// vision/calibrate.hpp
// Stereo calibration from pairs of board images (Zhang's method as in cv::calibrateCamera, then
// cv::stereoCalibrate): detection with sub-pixel corners, mono calibration per camera, per-view
// reprojection errors with outlier views dropped, then the stereo extrinsics with the intrinsics
// fixed. The joint refinement (intrinsics free) is kept only when a leave-one-view-out check says it
// predicts held-out views better: each view in turn is left out, both strategies are calibrated on
// the rest, and the left-out view's epipolar and reprojection errors are measured. Optionally a
// world frame from one more pair with the board in the membrane plane.
#pragma once

#include <opencv2/core.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vision/rig.hpp"

namespace beatsim::vision {

// Calibration input that cannot give a rig (too few views, unreadable images, bad board text).
class CalibrationError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct BoardSpec {
  enum class Kind { chessboard, circles } kind = Kind::chessboard;
  cv::Size pattern{9, 6};  // inner corners (chessboard) or dots (circles), columns x rows
  double square = 30;      // corner or dot-centre spacing, mm

  // "9x6" (chessboard inner corners) or "circles6x6" (symmetric dot grid); throws CalibrationError.
  static BoardSpec parse(const std::string& text, double square_mm);
  std::vector<cv::Point3f> object_points() const;  // board frame, z = 0, mm
};

// Board points in one image; empty when not found.
std::vector<cv::Point2f> detect_board(const cv::Mat& gray, const BoardSpec& board);

// OpenCV's distortion models that calibration estimates: 5 (k1 k2 p1 p2 k3), 8 (CALIB_RATIONAL_MODEL)
// or 12 coefficients (CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL). The tilted 14-coefficient
// model can be loaded from a rig file but is not calibrated here.
enum class DistortionModel { standard, rational, thin_prism };
// "standard" | "rational" | "thin-prism"; throws CalibrationError.
DistortionModel parse_distortion_model(const std::string& text);

struct CalibrationOptions {
  DistortionModel model = DistortionModel::standard;
  bool leave_one_out = true;    // the held-out check (and the choice of the joint refinement)
  int min_views = 5;            // fewer valid views than this is an error
  double outlier_factor = 3.0;  // a view whose error exceeds factor * median (and 0.3 px) is dropped
  bool verbose = false;         // progress on stderr
};

// What a calibration without one view predicts for that view (px). NaN when not measured.
struct HeldOut {
  double epipolar = std::numeric_limits<double>::quiet_NaN();      // mean distance to the epipolar lines
  double reprojection = std::numeric_limits<double>::quiet_NaN();  // RMS, board pose from both views
};

struct ViewReport {
  std::string left, right;
  bool detected = false;
  bool dropped = false;   // an outlier, excluded from the final solve
  double error_left = 0;  // RMS reprojection error of the view, mono calibration (px)
  double error_right = 0;
  HeldOut fixed, joint;  // leave-one-view-out: intrinsics fixed, and the joint refinement
};

struct CalibrationResult {
  StereoRig rig;
  std::vector<ViewReport> views;
  double rms_left = 0, rms_right = 0;  // mono RMS over used views (px)
  double rms_stereo = 0;               // cv::stereoCalibrate RMS (px)
  double epipolar_mean = 0;            // mean distance of points to their epipolar lines (px)
  int views_used = 0;
  bool joint = false;                      // the joint refinement was kept (the held-out check said it helps)
  HeldOut held_out_fixed, held_out_joint;  // means over the used views; NaN without the check
};

struct MonoCalibration {
  Camera camera;
  cv::Size size;
  double rms = 0;                   // px
  std::vector<double> view_errors;  // px, per used view
  std::vector<double> held_out;     // px, per used view: RMS with the camera calibrated without it
  std::vector<std::string> failed;  // files where the board was not found
};

// One camera from board images (cv::calibrateCamera, options.model). Throws
// CalibrationError when fewer than options.min_views views are usable.
MonoCalibration calibrate_camera(const std::vector<std::string>& files, const BoardSpec& board,
                                 const CalibrationOptions& options = {});

// left_files[i] and right_files[i] form one pair. Throws CalibrationError on too few views.
CalibrationResult calibrate_stereo(const std::vector<std::string>& left_files,
                                   const std::vector<std::string>& right_files, const BoardSpec& board,
                                   const CalibrationOptions& options = {});

// Mean epipolar error of corresponding (distorted) points under a rig, as OpenCV's stereo_calib
// sample computes it: undistort with K/D (keeping pixel units), epilines from F, |ax+by+c| averaged
// over both directions.
double mean_epipolar_error(const StereoRig& rig, const std::vector<std::vector<cv::Point2f>>& left,
                           const std::vector<std::vector<cv::Point2f>>& right);

// The paper's extra extrinsic step: with the board lying in the membrane plane in this pair, sets
// R_wl, t_wl so that the world origin is the board centre, x along the board rows, z towards the
// cameras. Board pose from both views (least squares over stereo reprojection).
void set_world_from_board(StereoRig& rig, const std::string& left_file, const std::string& right_file,
                          const BoardSpec& board);

}  // namespace beatsim::vision
