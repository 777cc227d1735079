#include "fem/roark_fit.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace beatsim::fem {
namespace {

// The dots a fit may use, and their deflections.
struct Samples {
  Eigen::MatrixX2d s;
  Eigen::VectorXd y;
};

// The projected problem: for a load position q, the unit-load deflections g (eq. 4.2), the best
// load W(q) = g.y / g.g and the residual y - W g.
struct Projected {
  double W = 0;
  double cost = std::numeric_limits<double>::infinity();  // |y - W g|^2
  Eigen::VectorXd r;
};

Projected project(const Samples& d, const Eigen::Vector2d& q, const Plate& plate) {
  Projected p;
  Eigen::VectorXd g(d.y.size());
  for (Eigen::Index k = 0; k < g.size(); ++k) g(k) = roark_deflection(1.0, q, d.s.row(k).transpose(), plate);
  const double gg = g.squaredNorm();
  if (!(gg > 0) || !g.allFinite()) return p;
  p.W = g.dot(d.y) / gg;
  p.r = d.y - p.W * g;
  p.cost = p.r.squaredNorm();
  return p;
}

// Best start among a grid over the disc and the dots themselves (positive loads only).
Eigen::Vector2d start_point(const Samples& d, const Plate& plate, const RoarkFitOptions& o, double r_max) {
  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  auto consider = [&](const Eigen::Vector2d& q) {
    if (q.norm() > r_max) return;
    const Projected p = project(d, q, plate);
    if (p.W > 0 && p.cost < best_cost) best_cost = p.cost, best = q;
  };
  for (Eigen::Index k = 0; k < d.s.rows(); ++k) consider(d.s.row(k).transpose());
  const int n = static_cast<int>(std::floor(r_max / o.start_grid));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) consider(Eigen::Vector2d(i * o.start_grid, j * o.start_grid));
  return best;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

bool inside_convex_hull(const Eigen::MatrixX2d& points, const Eigen::Vector2d& p, double tolerance) {
  std::vector<Eigen::Vector2d> pts;
  for (Eigen::Index k = 0; k < points.rows(); ++k) pts.emplace_back(points.row(k).transpose());
  if (pts.empty()) return false;
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  // Andrew's monotone chain: counter-clockwise hull without collinear points.
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t h = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (h >= 2 && cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, lower = h + 1; i-- > 0;) {
    while (h >= lower && cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  hull.resize(h > 1 ? h - 1 : h);
  double distance = std::numeric_limits<double>::infinity();
  bool inside = hull.size() >= 3;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    if (cross(a, b, p) < 0) inside = false;
    distance = std::min(distance, segment_distance(p, a, b));
  }
  return inside || distance <= tolerance;
}

RoarkFit fit_roark(const Eigen::MatrixX2d& dots_xy, const Eigen::VectorXd& deflection,
                   const std::vector<std::uint8_t>& valid, const Plate& plate, const RoarkFitOptions& o) {
  if (deflection.size() != dots_xy.rows() || (!valid.empty() && valid.size() != std::size_t(dots_xy.rows())))
    throw std::invalid_argument("fit_roark: " + std::to_string(dots_xy.rows()) + " dots, " +
                                std::to_string(deflection.size()) + " deflections and " +
                                std::to_string(valid.size()) + " valid flags differ in number");
  RoarkFit fit;
  const double r_max = plate.radius - o.rim_margin;
  std::vector<Eigen::Index> used;
  for (Eigen::Index k = 0; k < dots_xy.rows(); ++k)
    if ((valid.empty() || valid[std::size_t(k)]) && std::isfinite(deflection(k)) &&
        dots_xy.row(k).allFinite() && dots_xy.row(k).norm() < plate.radius * (1 - 1e-9))
      used.push_back(k);
  fit.used_dots = static_cast<int>(used.size());
  if (fit.used_dots < std::max(o.min_dots, 3)) {
    fit.flag = "only " + std::to_string(fit.used_dots) + " valid dots (need " +
               std::to_string(std::max(o.min_dots, 3)) + ")";
    return fit;
  }
  Samples d{Eigen::MatrixX2d(fit.used_dots, 2), Eigen::VectorXd(fit.used_dots)};
  for (std::size_t i = 0; i < used.size(); ++i) {
    d.s.row(Eigen::Index(i)) = dots_xy.row(used[i]);
    d.y(Eigen::Index(i)) = deflection(used[i]);
  }
  const double yy = d.y.squaredNorm();
  if (!(yy > 0)) {
    fit.flag = "no dot deflects";
    return fit;
  }

  // Levenberg-Marquardt on the load position of the projected residual; Jacobian by central
  // differences (eq. 4.2 is C1 in q, its r^2 ln r term has no second derivative at a dot).
  Eigen::Vector2d q = start_point(d, plate, o, r_max);
  Projected cur = project(d, q, plate);
  double mu = 1e-3;
  constexpr double h = 1e-4;  // mm
  for (fit.iterations = 0; fit.iterations < o.max_iterations; ++fit.iterations) {
    Eigen::MatrixX2d J(d.y.size(), 2);
    for (int a = 0; a < 2; ++a) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(a) = h;
      J.col(a) = (project(d, q + dq, plate).r - project(d, q - dq, plate).r) / (2 * h);
    }
    const Eigen::Matrix2d JtJ = J.transpose() * J;
    const Eigen::Vector2d grad = J.transpose() * cur.r;
    bool accepted = false;
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    while (mu < 1e12) {
      Eigen::Matrix2d A = JtJ;
      A.diagonal() += mu * (JtJ.diagonal().array() + 1e-12 * yy).matrix();
      step = -A.ldlt().solve(grad);
      Eigen::Vector2d trial = q + step;
      if (trial.norm() > r_max) trial *= r_max / trial.norm();
      const Projected next = project(d, trial, plate);
      if (next.cost < cur.cost) {
        step = trial - q;
        q = trial;
        cur = next;
        mu = std::max(mu / 3, 1e-9);
        accepted = true;
        break;
      }
      mu *= 4;
    }
    // No descent left within numerics (mu exhausted) is a stationary point too.
    if (!accepted || step.norm() < o.tolerance) {
      fit.converged = true;
      ++fit.iterations;
      break;
    }
  }
  fit.force = cur.W;
  fit.location = q;
  fit.rms_residual_mm = std::sqrt(cur.cost / static_cast<double>(d.y.size()));
  fit.relative_misfit = std::sqrt(cur.cost / yy);
  fit.inside_hull = inside_convex_hull(d.s, q, o.hull_tolerance);
  if (!fit.converged)
    fit.flag = "no convergence in " + std::to_string(o.max_iterations) + " iterations";
  else if (!(fit.force > 0))
    fit.flag = "no positive load explains the deflections";
  else if (!fit.inside_hull)
    fit.flag = "load outside the valid dots' hull";
  fit.ok = fit.flag.empty();
  return fit;
}

RoarkFit fit_roark_to_tracks(const Eigen::MatrixX2d& tracked_xy, const Eigen::MatrixX3d& d,
                             const std::vector<std::uint8_t>& valid, const Plate& plate,
                             const RoarkFitOptions& options) {
  if (d.rows() != tracked_xy.rows())
    throw std::invalid_argument("fit_roark_to_tracks: " + std::to_string(tracked_xy.rows()) + " dots but " +
                                std::to_string(d.rows()) + " displacements");
  return fit_roark(tracked_xy, -d.col(2), valid, plate, options);
}

}  // namespace beatsim::fem
