#include "vision/twin/chessboard.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "vision/twin/camera.hpp"

namespace beatsim::vision {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument("twin chessboard: " + field + ": " + problem);
}

}  // namespace

ChessboardSurface::ChessboardSurface(TwinChessboard board) : b_(std::move(board)) {
  require(b_.cols >= 2 && b_.rows >= 2 && b_.cols <= 100 && b_.rows <= 100, "size",
          "needs 2..100 inner corners each way");
  require(std::isfinite(b_.square) && b_.square > 0, "square", "must be positive (mm)");
  require(b_.t.allFinite() && b_.R.allFinite() &&
              (b_.R.transpose() * b_.R - Eigen::Matrix3d::Identity()).norm() < 1e-9 && b_.R.determinant() > 0,
          "pose", "R must be a rotation and t finite");
}

Eigen::Vector3d ChessboardSurface::position(const Eigen::Vector2d& uv) const {
  return b_.R * Eigen::Vector3d(uv.x(), uv.y(), 0) + b_.t;
}

bool ChessboardSurface::initial_guess(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector2d& uv,
                                      double& s) const {
  const Eigen::Vector3d ob = b_.R.transpose() * (o - b_.t), db = b_.R.transpose() * d;  // board frame
  if (!(std::abs(db.z()) > 1e-9)) return false;
  s = -ob.z() / db.z();
  if (!(s > 0)) return false;
  uv = (ob + s * db).head<2>();
  return true;
}

float ChessboardSurface::albedo(const Eigen::Vector2d& uv) const {
  const double q = b_.square;
  const double ci = std::floor(uv.x() / q), cj = std::floor(uv.y() / q);
  if (ci < -2 || cj < -2 || ci > b_.cols + 1 || cj > b_.rows + 1) return b_.background;  // off the sheet
  if (ci < -1 || cj < -1 || ci > b_.cols - 1 || cj > b_.rows - 1) return b_.white;       // margin
  return (static_cast<long>(ci + cj) % 2 == 0) ? b_.black : b_.white;
}

std::vector<Eigen::Vector3d> ChessboardSurface::corners() const {
  std::vector<Eigen::Vector3d> out;
  for (int j = 0; j < b_.rows; ++j)
    for (int i = 0; i < b_.cols; ++i) out.push_back(position(Eigen::Vector2d(i * b_.square, j * b_.square)));
  return out;
}

std::vector<TwinChessboard> chessboard_poses(const StereoRig& rig, const TwinChessboard& board, int count,
                                             std::uint64_t seed, double max_tilt_deg, double margin_px) {
  require(count >= 1 && count <= 10000, "count", "must lie in 1..10000");
  require(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0 && max_tilt_deg < 80, "max_tilt_deg",
          "must lie in [0, 80)");
  const ChessboardSurface check(board);  // validates the board
  (void)check;
  const double deg = std::numbers::pi / 180;
  const Eigen::Vector3d centre((board.cols - 1) * board.square / 2, (board.rows - 1) * board.square / 2, 0);
  const CameraPose L = left_pose(rig), Rp = right_pose(rig);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<TwinChessboard> poses;
  for (int attempt = 0; attempt < 2000 * count && static_cast<int>(poses.size()) < count; ++attempt) {
    TwinChessboard b = board;
    b.R = (Eigen::AngleAxisd(25 * deg * u(rng), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(max_tilt_deg * deg * u(rng), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(max_tilt_deg * deg * u(rng), Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
    const Eigen::Vector3d shift(25 * u(rng), 20 * u(rng), 40 * u(rng));
    b.t = shift - b.R * centre;
    const Eigen::Vector3d normal = b.R.col(2);
    // Face both cameras at no more than 70 degrees from the line of sight.
    const Eigen::Vector3d mid = b.R * centre + b.t;
    if (std::abs(normal.dot((L.centre - mid).normalized())) < std::cos(70 * deg) ||
        std::abs(normal.dot((Rp.centre - mid).normalized())) < std::cos(70 * deg))
      continue;
    bool ok = true;
    for (int j = -1; j <= board.rows && ok; ++j)
      for (int i = -1; i <= board.cols && ok; ++i) {
        const Eigen::Vector3d X = b.R * Eigen::Vector3d(i * board.square, j * board.square, 0) + b.t;
        const PointTruth t = observe(rig, X);
        for (const Eigen::Vector2d& px : {t.left, t.right})
          ok = ok && t.in_left && t.in_right && px.x() >= margin_px && px.y() >= margin_px &&
               px.x() <= rig.image_width - 1 - margin_px && px.y() <= rig.image_height - 1 - margin_px;
      }
    if (ok) poses.push_back(b);
  }
  require(static_cast<int>(poses.size()) == count, "poses",
          "the rig sees too few poses of this board with the margin (found " + std::to_string(poses.size()) +
              " of " + std::to_string(count) + "); use a smaller square or a smaller tilt");
  return poses;
}

}  // namespace beatsim::vision
