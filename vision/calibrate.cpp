// vision/calibrate.cpp
#include "vision/calibrate.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>

#include "vision/detail/cv_eigen.hpp"

namespace beatsim::vision {
namespace {

using detail::to_cv;
using detail::to_eigen;

cv::Mat read_gray(const std::string& file) {
  cv::Mat img = cv::imread(file, cv::IMREAD_GRAYSCALE);
  if (img.empty())
    throw CalibrationError(file + ": cannot read the image (missing, unreadable or truncated)");
  return img;
}

// RMS reprojection error of one view.
double view_error(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                  const cv::Mat& rvec, const cv::Mat& tvec, const cv::Mat& K, const cv::Mat& D) {
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, K, D, proj);
  double sum = 0;
  for (size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f d = proj[i] - img[i];
    sum += static_cast<double>(d.dot(d));
  }
  return std::sqrt(sum / static_cast<double>(img.size()));
}

// The smallest distance between neighbouring corners of a detected board (px).
double corner_spacing(const std::vector<cv::Point2f>& pts, cv::Size pattern) {
  double d = std::numeric_limits<double>::infinity();
  for (int r = 0; r < pattern.height; ++r)
    for (int c = 0; c < pattern.width; ++c) {
      const cv::Point2f p = pts[static_cast<size_t>(r * pattern.width + c)];
      if (c + 1 < pattern.width)
        d = std::min(d,
                     static_cast<double>(cv::norm(pts[static_cast<size_t>(r * pattern.width + c + 1)] - p)));
      if (r + 1 < pattern.height)
        d = std::min(
            d, static_cast<double>(cv::norm(pts[static_cast<size_t>((r + 1) * pattern.width + c)] - p)));
    }
  return d;
}

// cornerSubPix half-window per px of corner spacing (on Bouguet's pairs 0.3 gives 0.18 px mono RMS
// against 0.23 at a fixed half-window of 3 and 0.41 at 11).
constexpr double kWindowPerSquare = 0.3;

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

BoardSpec BoardSpec::parse(const std::string& text, double square_mm) {
  // "[circles]COLSxROWS", parsed by hand (GCC 12 warns falsely on std::regex under ASan).
  const std::string prefix = "circles";
  const bool circles = text.rfind(prefix, 0) == 0;
  const std::string dims = circles ? text.substr(prefix.size()) : text;
  const size_t x = dims.find('x');
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.size() < 4 &&
           std::all_of(d.begin(), d.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
  };
  if (x == std::string::npos || !digits(dims.substr(0, x)) || !digits(dims.substr(x + 1)))
    throw CalibrationError("--board '" + text +
                           "': expected COLSxROWS (chessboard inner corners, e.g. 9x6) "
                           "or circlesCOLSxROWS (dot grid, e.g. circles6x6)");
  BoardSpec b;
  b.kind = circles ? Kind::circles : Kind::chessboard;
  b.pattern = cv::Size(std::stoi(dims.substr(0, x)), std::stoi(dims.substr(x + 1)));
  if (b.pattern.width < 2 || b.pattern.height < 2 || b.pattern.width > 100 || b.pattern.height > 100)
    throw CalibrationError("--board '" + text + "': each dimension must be between 2 and 100");
  if (!(square_mm > 0) || !std::isfinite(square_mm))
    throw CalibrationError("--square " + std::to_string(square_mm) + ": must be a positive length in mm");
  b.square = square_mm;
  return b;
}

std::vector<cv::Point3f> BoardSpec::object_points() const {
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < pattern.height; ++r)
    for (int c = 0; c < pattern.width; ++c)
      pts.emplace_back(static_cast<float>(c * square), static_cast<float>(r * square), 0.f);
  return pts;
}

std::vector<cv::Point2f> detect_board(const cv::Mat& gray, const BoardSpec& board) {
  std::vector<cv::Point2f> pts;
  if (board.kind == BoardSpec::Kind::circles) {
    if (!cv::findCirclesGrid(gray, board.pattern, pts, cv::CALIB_CB_SYMMETRIC_GRID)) pts.clear();
    return pts;
  }
  if (!cv::findChessboardCorners(gray, board.pattern, pts,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    pts.clear();
    return pts;
  }
  // The refinement window must hold one corner's X-junction and no neighbour's: a fixed 23 x 23 px
  // window straddles neighbouring corners on a board seen small (Bouguet's pairs: squares of about
  // 20 px) and biases the fit (there: 0.41 instead of 0.20 px mono RMS, 0.5 mm on the baseline).
  const int half =
      std::clamp(static_cast<int>(std::floor(kWindowPerSquare * corner_spacing(pts, board.pattern))), 2, 11);
  cv::cornerSubPix(gray, pts, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-4));
  return pts;
}

double mean_epipolar_error(const StereoRig& rig, const std::vector<std::vector<cv::Point2f>>& left,
                           const std::vector<std::vector<cv::Point2f>>& right) {
  const cv::Mat K1 = to_cv(rig.left.K), K2 = to_cv(rig.right.K);
  const cv::Mat D1 = to_cv(rig.left.D).reshape(1, 1), D2 = to_cv(rig.right.D).reshape(1, 1);
  // F = K2^-T [T]x R K1^-1
  Eigen::Matrix3d Tx;
  Tx << 0, -rig.T.z(), rig.T.y(), rig.T.z(), 0, -rig.T.x(), -rig.T.y(), rig.T.x(), 0;
  const Eigen::Matrix3d F = rig.right.K.inverse().transpose() * Tx * rig.R * rig.left.K.inverse();
  const cv::Mat Fc = to_cv(F);
  double sum = 0;
  size_t n = 0;
  for (size_t v = 0; v < left.size(); ++v) {
    std::vector<cv::Point2f> l, r;
    cv::undistortPoints(left[v], l, K1, D1, cv::noArray(), K1);
    cv::undistortPoints(right[v], r, K2, D2, cv::noArray(), K2);
    std::vector<cv::Vec3f> lines_r, lines_l;
    cv::computeCorrespondEpilines(l, 1, Fc, lines_r);
    cv::computeCorrespondEpilines(r, 2, Fc, lines_l);
    for (size_t i = 0; i < l.size(); ++i) {
      sum += static_cast<double>(std::abs(r[i].x * lines_r[i][0] + r[i].y * lines_r[i][1] + lines_r[i][2]) +
                                 std::abs(l[i].x * lines_l[i][0] + l[i].y * lines_l[i][1] + lines_l[i][2]));
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

namespace {

int model_flags(DistortionModel m) {
  switch (m) {
    case DistortionModel::rational:
      return cv::CALIB_RATIONAL_MODEL;
    case DistortionModel::thin_prism:
      return cv::CALIB_RATIONAL_MODEL | cv::CALIB_THIN_PRISM_MODEL;
    case DistortionModel::standard:
      break;
  }
  return 0;
}

// The coefficients of a model (OpenCV returns 14 with the unused ones zero).
int model_count(int flags) {
  if (flags & cv::CALIB_THIN_PRISM_MODEL) return 12;
  return (flags & cv::CALIB_RATIONAL_MODEL) ? 8 : 5;
}

cv::Mat first_coefficients(const cv::Mat& D, int n) {
  const cv::Mat row = D.reshape(1, 1);
  return row.colRange(0, std::min(n, row.cols)).clone();
}

const cv::TermCriteria kTight(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-10);

using Views = std::vector<std::vector<cv::Point2f>>;

// cv::calibrateCamera on the views; per-view RMS into errs when given.
double mono_calibrate(const std::vector<cv::Point3f>& obj_one, const Views& pts, cv::Size size, int flags,
                      cv::Mat& K, cv::Mat& D, std::vector<double>* errs) {
  const std::vector<std::vector<cv::Point3f>> obj(pts.size(), obj_one);
  std::vector<cv::Mat> rv, tv;
  K = cv::Mat();
  D = cv::Mat();
  const double rms = cv::calibrateCamera(obj, pts, size, K, D, rv, tv, flags, kTight);
  D = first_coefficients(D, model_count(flags));
  if (errs) {
    errs->resize(pts.size());
    for (size_t v = 0; v < pts.size(); ++v) (*errs)[v] = view_error(obj_one, pts[v], rv[v], tv[v], K, D);
  }
  return rms;
}

StereoRig to_rig(cv::Size size, const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2,
                 const cv::Mat& R, const cv::Mat& T) {
  StereoRig rig;
  rig.image_width = size.width;
  rig.image_height = size.height;
  rig.left.K = to_eigen<3, 3>(K1);
  rig.left.D = detail::to_eigen_vector(D1);
  rig.right.K = to_eigen<3, 3>(K2);
  rig.right.D = detail::to_eigen_vector(D2);
  rig.R = to_eigen<3, 3>(R);
  rig.T = to_eigen<3, 1>(T);
  return rig;
}

// Both strategies on one set of views: mono calibrations, the extrinsics with the intrinsics fixed
// (`fixed`), and from there the joint refinement of everything (`joint`, when asked for).
struct StereoSolve {
  StereoRig fixed, joint;
  double rms_left = 0, rms_right = 0, rms_fixed = 0, rms_joint = 0;
};

StereoSolve solve_stereo(const std::vector<cv::Point3f>& obj_one, const Views& pl, const Views& pr,
                         cv::Size size, int flags, bool with_joint) {
  StereoSolve s;
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  s.rms_left = mono_calibrate(obj_one, pl, size, flags, K1, D1, nullptr);
  s.rms_right = mono_calibrate(obj_one, pr, size, flags, K2, D2, nullptr);
  const std::vector<std::vector<cv::Point3f>> obj(pl.size(), obj_one);
  s.rms_fixed = cv::stereoCalibrate(obj, pl, pr, K1, D1, K2, D2, size, R, T, E, F,
                                    cv::CALIB_FIX_INTRINSIC | flags, kTight);
  const int n = model_count(flags);
  s.fixed = to_rig(size, K1, first_coefficients(D1, n), K2, first_coefficients(D2, n), R, T);
  if (with_joint) {
    s.rms_joint = cv::stereoCalibrate(obj, pl, pr, K1, D1, K2, D2, size, R, T, E, F,
                                      cv::CALIB_USE_INTRINSIC_GUESS | flags, kTight);
    s.joint = to_rig(size, K1, first_coefficients(D1, n), K2, first_coefficients(D2, n), R, T);
  }
  return s;
}

// Board pose (left camera from board) fitted to both views by Gauss-Newton on the stereo
// reprojection error, started from solvePnP on the left view. Returns the stereo RMS (px).
double board_pose(const StereoRig& rig, const std::vector<cv::Point3f>& obj,
                  const std::vector<cv::Point2f>& pl, const std::vector<cv::Point2f>& pr,
                  Eigen::Matrix3d& R_lb, Eigen::Vector3d& t_lb) {
  const cv::Mat K1 = to_cv(rig.left.K), D1 = to_cv(rig.left.D).reshape(1, 1);
  const cv::Mat K2 = to_cv(rig.right.K), D2 = to_cv(rig.right.D).reshape(1, 1);
  cv::Mat rvec, tvec;
  cv::solvePnP(obj, pl, K1, D1, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  Eigen::Matrix<double, 6, 1> p;
  for (int i = 0; i < 3; ++i) p(i) = rvec.at<double>(i), p(3 + i) = tvec.at<double>(i);
  const auto residual = [&](const Eigen::Matrix<double, 6, 1>& q) {
    const cv::Mat rv = (cv::Mat_<double>(3, 1) << q(0), q(1), q(2));
    const cv::Mat tv = (cv::Mat_<double>(3, 1) << q(3), q(4), q(5));
    cv::Mat Rb;
    cv::Rodrigues(rv, Rb);
    const cv::Mat Rr = to_cv(rig.R) * Rb, tr = to_cv(rig.R) * tv + to_cv(rig.T);
    cv::Mat rvr;
    cv::Rodrigues(Rr, rvr);
    std::vector<cv::Point2f> a, b;
    cv::projectPoints(obj, rv, tv, K1, D1, a);
    cv::projectPoints(obj, rvr, tr, K2, D2, b);
    Eigen::VectorXd res(4 * static_cast<long>(obj.size()));
    for (size_t i = 0; i < obj.size(); ++i) {
      const long k = 4 * static_cast<long>(i);
      res(k) = a[i].x - pl[i].x, res(k + 1) = a[i].y - pl[i].y;
      res(k + 2) = b[i].x - pr[i].x, res(k + 3) = b[i].y - pr[i].y;
    }
    return res;
  };
  for (int it = 0; it < 10; ++it) {
    const Eigen::VectorXd r0 = residual(p);
    Eigen::MatrixXd J(r0.size(), 6);
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 6, 1> q = p;
      const double h = j < 3 ? 1e-6 : 1e-4;
      q(j) += h;
      J.col(j) = (residual(q) - r0) / h;
    }
    const Eigen::Matrix<double, 6, 1> step = (J.transpose() * J).ldlt().solve(-J.transpose() * r0);
    p += step;
    if (step.norm() < 1e-10) break;
  }
  cv::Mat Rb;
  const cv::Mat rv_final = (cv::Mat_<double>(3, 1) << p(0), p(1), p(2));
  cv::Rodrigues(rv_final, Rb);
  R_lb = to_eigen<3, 3>(Rb);
  t_lb = p.tail<3>();
  const Eigen::VectorXd r = residual(p);
  // RMS over both views' points (each point contributes an x and a y residual).
  return std::sqrt(r.squaredNorm() / (static_cast<double>(r.size()) / 2.0));
}

HeldOut held_out(const StereoRig& rig, const std::vector<cv::Point3f>& obj,
                 const std::vector<cv::Point2f>& pl, const std::vector<cv::Point2f>& pr) {
  HeldOut h;
  h.epipolar = mean_epipolar_error(rig, {pl}, {pr});
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  h.reprojection = board_pose(rig, obj, pl, pr, R, t);
  return h;
}

}  // namespace

DistortionModel parse_distortion_model(const std::string& text) {
  if (text == "standard") return DistortionModel::standard;
  if (text == "rational") return DistortionModel::rational;
  if (text == "thin-prism") return DistortionModel::thin_prism;
  throw CalibrationError("--model '" + text +
                         "': expected standard (5 coefficients), rational (8) or thin-prism (12)");
}

CalibrationResult calibrate_stereo(const std::vector<std::string>& left_files,
                                   const std::vector<std::string>& right_files, const BoardSpec& board,
                                   const CalibrationOptions& options) {
  if (left_files.size() != right_files.size())
    throw CalibrationError("calibration: " + std::to_string(left_files.size()) + " left images but " +
                           std::to_string(right_files.size()) + " right images; they must pair up");
  CalibrationResult result;
  Views pts_l, pts_r;
  std::vector<size_t> view_of;  // index into result.views
  cv::Size size;
  for (size_t i = 0; i < left_files.size(); ++i) {
    ViewReport view;
    view.left = left_files[i];
    view.right = right_files[i];
    const cv::Mat l = read_gray(left_files[i]), r = read_gray(right_files[i]);
    if (size.empty()) size = l.size();
    if (l.size() != size || r.size() != size)
      throw CalibrationError(left_files[i] + " / " + right_files[i] +
                             ": image size differs from the first pair's " + std::to_string(size.width) +
                             "x" + std::to_string(size.height));
    auto cl = detect_board(l, board), cr = detect_board(r, board);
    view.detected = !cl.empty() && !cr.empty();
    if (options.verbose)
      std::cerr << "calibrate: view " << i + 1 << "/" << left_files.size()
                << (view.detected ? " found" : " FAILED") << "\n";
    if (view.detected) {
      pts_l.push_back(std::move(cl));
      pts_r.push_back(std::move(cr));
      view_of.push_back(result.views.size());
    }
    result.views.push_back(view);
  }
  const auto too_few = [&](size_t n, const std::string& why) {
    if (n < static_cast<size_t>(options.min_views))
      throw CalibrationError("calibration: only " + std::to_string(n) + " valid views " + why +
                             " (need at least " + std::to_string(options.min_views) + ")");
  };
  too_few(pts_l.size(), "with the board found in both images");

  const std::vector<cv::Point3f> obj_one = board.object_points();
  const int flags = model_flags(options.model);
  cv::Mat K1, D1, K2, D2;
  std::vector<double> el, er;
  mono_calibrate(obj_one, pts_l, size, flags, K1, D1, &el);
  mono_calibrate(obj_one, pts_r, size, flags, K2, D2, &er);
  // Drop outlier views (either camera), then calibrate again on the rest.
  const double gate_l = std::max(0.3, options.outlier_factor * median(el));
  const double gate_r = std::max(0.3, options.outlier_factor * median(er));
  Views keep_l, keep_r;
  std::vector<size_t> keep_view;
  for (size_t v = 0; v < pts_l.size(); ++v) {
    ViewReport& rep = result.views[view_of[v]];
    rep.error_left = el[v];
    rep.error_right = er[v];
    rep.dropped = el[v] > gate_l || er[v] > gate_r;
    if (!rep.dropped) {
      keep_l.push_back(pts_l[v]);
      keep_r.push_back(pts_r[v]);
      keep_view.push_back(view_of[v]);
    }
  }
  too_few(keep_l.size(), "after dropping outlier views");
  if (keep_l.size() != pts_l.size()) {
    mono_calibrate(obj_one, keep_l, size, flags, K1, D1, &el);
    mono_calibrate(obj_one, keep_r, size, flags, K2, D2, &er);
    for (size_t v = 0; v < keep_view.size(); ++v) {
      result.views[keep_view[v]].error_left = el[v];
      result.views[keep_view[v]].error_right = er[v];
    }
  }
  const StereoSolve all = solve_stereo(obj_one, keep_l, keep_r, size, flags, true);
  result.rms_left = all.rms_left;
  result.rms_right = all.rms_right;
  // Leave one view out: both strategies without view v, judged on view v.
  if (options.leave_one_out && keep_l.size() > 3) {  // three views still calibrate a camera
    double ef = 0, rf = 0, ej = 0, rj = 0;
    for (size_t v = 0; v < keep_l.size(); ++v) {
      Views tl = keep_l, tr = keep_r;
      tl.erase(tl.begin() + static_cast<long>(v));
      tr.erase(tr.begin() + static_cast<long>(v));
      const StereoSolve fold = solve_stereo(obj_one, tl, tr, size, flags, true);
      ViewReport& rep = result.views[keep_view[v]];
      rep.fixed = held_out(fold.fixed, obj_one, keep_l[v], keep_r[v]);
      rep.joint = held_out(fold.joint, obj_one, keep_l[v], keep_r[v]);
      ef += rep.fixed.epipolar, rf += rep.fixed.reprojection;
      ej += rep.joint.epipolar, rj += rep.joint.reprojection;
      if (options.verbose) std::cerr << "calibrate: held-out check " << v + 1 << "/" << keep_l.size() << "\n";
    }
    const double n = static_cast<double>(keep_l.size());
    result.held_out_fixed = {ef / n, rf / n};
    result.held_out_joint = {ej / n, rj / n};
    // The joint refinement frees 18 more parameters; keep it only when it predicts unseen views
    // better on both measures.
    result.joint = ej < ef && rj < rf;
  }
  result.rig = result.joint ? all.joint : all.fixed;
  result.rms_stereo = result.joint ? all.rms_joint : all.rms_fixed;
  validate_rig(result.rig, "calibration result");
  result.views_used = static_cast<int>(keep_l.size());
  result.epipolar_mean = mean_epipolar_error(result.rig, keep_l, keep_r);
  return result;
}

MonoCalibration calibrate_camera(const std::vector<std::string>& files, const BoardSpec& board,
                                 const CalibrationOptions& options) {
  MonoCalibration res;
  std::vector<std::vector<cv::Point2f>> pts;
  for (const auto& f : files) {
    const cv::Mat img = read_gray(f);
    if (res.size.empty()) res.size = img.size();
    if (img.size() != res.size) throw CalibrationError(f + ": image size differs from the first image's");
    auto c = detect_board(img, board);
    if (c.empty())
      res.failed.push_back(f);
    else
      pts.push_back(std::move(c));
  }
  if (pts.size() < static_cast<size_t>(options.min_views))
    throw CalibrationError("calibration: only " + std::to_string(pts.size()) +
                           " valid views (need at least " + std::to_string(options.min_views) + ")");
  const std::vector<cv::Point3f> obj_one = board.object_points();
  const int flags = model_flags(options.model);
  cv::Mat K, D;
  res.rms = mono_calibrate(obj_one, pts, res.size, flags, K, D, &res.view_errors);
  res.camera.K = to_eigen<3, 3>(K);
  res.camera.D = detail::to_eigen_vector(D);
  // Held out: calibrated without view v, the board pose fitted to v alone (solvePnP), its RMS.
  if (options.leave_one_out && pts.size() > 3)
    for (size_t v = 0; v < pts.size(); ++v) {
      Views train = pts;
      train.erase(train.begin() + static_cast<long>(v));
      cv::Mat Kv, Dv, rvec, tvec;
      mono_calibrate(obj_one, train, res.size, flags, Kv, Dv, nullptr);
      cv::solvePnP(obj_one, pts[v], Kv, Dv, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
      res.held_out.push_back(view_error(obj_one, pts[v], rvec, tvec, Kv, Dv));
    }
  return res;
}

void set_world_from_board(StereoRig& rig, const std::string& left_file, const std::string& right_file,
                          const BoardSpec& board) {
  const cv::Mat l = read_gray(left_file), r = read_gray(right_file);
  if (l.cols != rig.image_width || l.rows != rig.image_height || r.size() != l.size())
    throw CalibrationError(left_file + ": world-frame image size disagrees with the rig");
  const auto pl = detect_board(l, board), pr = detect_board(r, board);
  if (pl.empty() || pr.empty())
    throw CalibrationError(left_file + " / " + right_file +
                           ": the world-frame board was not found in both images");
  const auto obj = board.object_points();
  Eigen::Matrix3d R_lb;  // left from board
  Eigen::Vector3d t_lb;
  board_pose(rig, obj, pl, pr, R_lb, t_lb);
  // World = board frame turned so z points towards the cameras (OpenCV boards have z into the
  // board), origin at the board centre.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector3d centre((board.pattern.width - 1) * board.square / 2,
                               (board.pattern.height - 1) * board.square / 2, 0);
  // X_b = R_lb^T (X_l - t_lb);  X_w = flip (X_b - centre)
  rig.R_wl = flip * R_lb.transpose();
  rig.t_wl = -flip * (R_lb.transpose() * t_lb + centre);
  validate_rig(rig, "world frame from " + left_file);
}

}  // namespace beatsim::vision
