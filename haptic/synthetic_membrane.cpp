#include "haptic/synthetic_membrane.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

namespace beatsim::haptic {
namespace {

// Ring triangulation of the disc: vertex 0 at the centre, ring k (1..R) has 6k vertices on the
// circle of radius k a / R; faces counter-clockwise seen from +z.
void ring_disc(double a, int R, std::vector<Eigen::Vector3d>& P, std::vector<Eigen::Vector3i>& F) {
  P.assign(1, Eigen::Vector3d::Zero());
  std::vector<int> first(static_cast<std::size_t>(R) + 1, 0);
  for (int k = 1; k <= R; ++k) {
    first[k] = static_cast<int>(P.size());
    for (int j = 0; j < 6 * k; ++j) {
      const double th = 2 * std::numbers::pi * j / (6.0 * k);
      P.emplace_back(a * k / R * std::cos(th), a * k / R * std::sin(th), 0.0);
    }
  }
  auto id = [&](int k, int j) { return k == 0 ? 0 : first[k] + (j % (6 * k)); };
  for (int k = 1; k <= R; ++k)
    for (int s = 0; s < 6; ++s)
      for (int t = 0; t < k; ++t) {
        const int o0 = id(k, s * k + t), o1 = id(k, s * k + t + 1);
        const int i0 = id(k - 1, s * (k - 1) + t);
        F.emplace_back(i0, o0, o1);
        if (t > 0) F.emplace_back(id(k - 1, s * (k - 1) + t - 1), o0, i0);
      }
  for (auto& f : F)  // orient towards +z
    if ((P[f[1]] - P[f[0]]).cross(P[f[2]] - P[f[0]]).z() < 0) std::swap(f[1], f[2]);
}

}  // namespace

RimMotion beating_rim(double radius) {
  return [radius](const Eigen::Vector3d& p, double t) {
    const double w = 2 * std::numbers::pi * 1.2;
    return Eigen::Vector3d(0, 0, 1.5 * std::sin(w * t) + 1.0 * (p.x() / radius) * std::sin(w * t + 0.5));
  };
}

SyntheticMembrane::SyntheticMembrane(SyntheticMembraneConfig config, RimMotion rim)
    : config_(config), motion_(std::move(rim)) {
  if (!(config.radius > 0) || config.rings < 2 || config.rings > 60 || !(config.centre_stiffness > 0))
    throw std::invalid_argument(
        "synthetic membrane: radius and centre stiffness must be > 0, rings in [2, 60]");
  if (config.contact_nodes < 3 || config.contact_nodes > fem::LocalModel::kMaxNodes)
    throw std::invalid_argument("synthetic membrane: contact_nodes must lie in [3, " +
                                std::to_string(fem::LocalModel::kMaxNodes) + "]");
  if (!motion_) throw std::invalid_argument("synthetic membrane: empty rim motion");
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> F;
  ring_disc(config.radius, config.rings, P, F);
  const int n = static_cast<int>(P.size());
  rest_ = make_surface(P, F);
  free_index_.assign(static_cast<std::size_t>(n), -1);
  const int first_rim = n - 6 * config.rings;
  for (int v = 0; v < n; ++v) {
    if (v >= first_rim) {
      rim_.push_back(v);
    } else {
      free_index_[v] = static_cast<int>(free_.size());
      free_.push_back(v);
    }
  }
  // Cotangent Laplacian: edge (i,j) weight (cot alpha + cot beta) / 2.
  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& f : F)
    for (int k = 0; k < 3; ++k) {
      const int i = f[(k + 1) % 3], j = f[(k + 2) % 3];
      const Eigen::Vector3d u = P[i] - P[f[k]], v = P[j] - P[f[k]];
      const double w = 0.5 * u.dot(v) / u.cross(v).norm();
      trip.emplace_back(i, j, -w);
      trip.emplace_back(j, i, -w);
      trip.emplace_back(i, i, w);
      trip.emplace_back(j, j, w);
    }
  L_.resize(n, n);
  L_.setFromTriplets(trip.begin(), trip.end());
  const int nf = static_cast<int>(free_.size()), nr = static_cast<int>(rim_.size());
  std::vector<Eigen::Triplet<double>> tff, tfr;
  for (int k = 0; k < L_.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L_, k); it; ++it) {
      const int fi = free_index_[it.row()];
      if (fi < 0) continue;
      const int fj = free_index_[it.col()];
      if (fj >= 0)
        tff.emplace_back(fi, fj, it.value());
      else
        tfr.emplace_back(fi, it.col() - first_rim, it.value());
    }
  L_ff_.resize(nf, nf);
  L_ff_.setFromTriplets(tff.begin(), tff.end());
  L_fr_.resize(nf, nr);
  L_fr_.setFromTriplets(tfr.begin(), tfr.end());
  solver_.compute(L_ff_);
  if (solver_.info() != Eigen::Success) throw std::runtime_error("synthetic membrane: factorisation failed");
  // Tension from the centre's stiffness: k = T / (L_ff^-1)_00.
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nf);
  e[free_index_[0]] = 1;
  const double compliance = solver_.solve(e)[free_index_[0]];
  tension_ = config.centre_stiffness * compliance;
  L_ *= tension_;
  L_ff_ *= tension_;
  L_fr_ *= tension_;
  solver_.compute(L_ff_);
  loads_.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  u_ = loads_;
  deformed_ = P;
}

void SyntheticMembrane::solve(double t, const std::vector<Eigen::Vector3d>& loads,
                              std::vector<Eigen::Vector3d>& u) const {
  const int n = rest_.vertex_count(), nf = static_cast<int>(free_.size()), nr = static_cast<int>(rim_.size());
  u.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  Eigen::MatrixXd ur(nr, 3), rhs(nf, 3);
  for (int r = 0; r < nr; ++r) ur.row(r) = motion_(rest_.positions[rim_[r]], t).transpose();
  for (int f = 0; f < nf; ++f) rhs.row(f) = loads[free_[f]].transpose();
  rhs -= L_fr_ * ur;
  const Eigen::MatrixXd uf = solver_.solve(rhs);
  for (int f = 0; f < nf; ++f) u[free_[f]] = uf.row(f).transpose();
  for (int r = 0; r < nr; ++r) u[rim_[r]] = ur.row(r).transpose();
}

std::vector<int> SyntheticMembrane::contact_set(const Eigen::Vector3d& point, int face) const {
  std::vector<int> c;
  if (face >= 0)
    for (int k = 0; k < 3; ++k)
      if (is_free(rest_.triangles[face][k])) c.push_back(rest_.triangles[face][k]);
  std::vector<int> order = free_;
  const int want = config_.contact_nodes;
  std::partial_sort(order.begin(), order.begin() + std::min<std::ptrdiff_t>(want + 3, std::ssize(order)),
                    order.end(), [&](int a, int b) {
                      return (deformed_[a] - point).squaredNorm() < (deformed_[b] - point).squaredNorm();
                    });
  for (int v : order) {
    if (static_cast<int>(c.size()) >= want) break;
    if (std::find(c.begin(), c.end(), v) == c.end()) c.push_back(v);
  }
  return c;
}

void SyntheticMembrane::local_model(const std::vector<int>& c, const std::vector<Eigen::Vector3d>& u,
                                    const std::vector<Eigen::Vector3d>& loads, fem::LocalModel& out) const {
  const int m = static_cast<int>(c.size()), nf = static_cast<int>(free_.size());
  if (m > fem::LocalModel::kMaxNodes)
    throw std::invalid_argument("synthetic membrane: contact set too large");
  // The scalar compliance of the free vertices restricted to c; K = T L (x) I3 keeps x, y, z apart.
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nf, m);
  for (int i = 0; i < m; ++i) {
    if (free_index_[c[i]] < 0) throw std::invalid_argument("synthetic membrane: contact node on the rim");
    E(free_index_[c[i]], i) = 1;
  }
  const Eigen::MatrixXd X = solver_.solve(E);
  Eigen::MatrixXd Ccc(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) Ccc(i, j) = X(free_index_[c[j]], i);
  const Eigen::MatrixXd Ks = Ccc.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  out = fem::LocalModel{};
  out.count = m;
  for (int i = 0; i < m; ++i) {
    out.nodes[i] = rest_.node_ids[c[i]];
    out.rest[i] = rest_.positions[c[i]];
    out.u0.segment<3>(3 * i) = u[c[i]];
    out.f0.segment<3>(3 * i) = loads[c[i]];
    for (int j = 0; j < m; ++j)
      out.stiffness.block<3, 3>(3 * i, 3 * j) = 0.5 * (Ks(i, j) + Ks(j, i)) * Eigen::Matrix3d::Identity();
  }
}

Eigen::VectorXd SyntheticMembrane::forces_with_prescribed(double t, const std::vector<Eigen::Vector3d>& loads,
                                                          const std::vector<int>& c,
                                                          const Eigen::VectorXd& u_c) const {
  const int n = rest_.vertex_count();
  std::vector<int> fixed_slot(static_cast<std::size_t>(n), -1);  // -2 rim, >= 0 index in c
  for (int r : rim_) fixed_slot[r] = -2;
  for (int i = 0; i < static_cast<int>(c.size()); ++i) fixed_slot[c[i]] = i;
  std::vector<int> rest_index(static_cast<std::size_t>(n), -1), others;
  for (int v = 0; v < n; ++v)
    if (fixed_slot[v] == -1) {
      rest_index[v] = static_cast<int>(others.size());
      others.push_back(v);
    }
  Eigen::MatrixXd prescribed = Eigen::MatrixXd::Zero(n, 3);
  for (int r : rim_) prescribed.row(r) = motion_(rest_.positions[r], t).transpose();
  for (int i = 0; i < static_cast<int>(c.size()); ++i)
    prescribed.row(c[i]) = u_c.segment<3>(3 * i).transpose();
  std::vector<Eigen::Triplet<double>> trip;
  const int no = static_cast<int>(others.size());
  Eigen::MatrixXd rhs(no, 3);
  for (int o = 0; o < no; ++o) rhs.row(o) = loads[others[o]].transpose();
  for (int k = 0; k < L_.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L_, k); it; ++it) {
      const int ro = rest_index[it.row()];
      if (ro < 0) continue;
      const int co = rest_index[it.col()];
      if (co >= 0)
        trip.emplace_back(ro, co, it.value());
      else
        rhs.row(ro) -= it.value() * prescribed.row(it.col());
    }
  Eigen::SparseMatrix<double> A(no, no);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  const Eigen::MatrixXd uo = ldlt.solve(rhs);
  Eigen::MatrixXd full = prescribed;
  for (int o = 0; o < no; ++o) full.row(others[o]) = uo.row(o);
  const Eigen::MatrixXd Lu = L_ * full;
  Eigen::VectorXd f(3 * static_cast<int>(c.size()));
  for (int i = 0; i < static_cast<int>(c.size()); ++i) f.segment<3>(3 * i) = Lu.row(c[i]).transpose();
  return f;
}

void SyntheticMembrane::refresh(double t, const ContactFeedback& feedback, std::uint64_t sequence,
                                ContactModel& out) {
  std::fill(loads_.begin(), loads_.end(), Eigen::Vector3d::Zero());
  const bool touching = feedback.contact && feedback.triangle >= 0 &&
                        feedback.triangle < rest_.triangle_count() && feedback.force_on_tissue.allFinite() &&
                        feedback.bary.allFinite();
  if (touching)
    for (int k = 0; k < 3; ++k) {
      const int v = rest_.triangles[feedback.triangle][k];
      if (is_free(v)) loads_[v] = feedback.bary[k] * feedback.force_on_tissue;
    }
  solve(t, loads_, u_);
  Eigen::Vector3d point = feedback.stylus.allFinite() ? feedback.stylus : Eigen::Vector3d::Zero();
  int face = -1;
  if (touching) {
    face = feedback.triangle;
    point.setZero();
    for (int k = 0; k < 3; ++k) point += feedback.bary[k] * deformed_[rest_.triangles[face][k]];
  }
  for (int v = 0; v < rest_.vertex_count(); ++v) deformed_[v] = rest_.positions[v] + u_[v];
  if (face < 0) {
    Surface& s = out.surface;
    if (s.positions.size() != deformed_.size()) s = rest_;
    set_positions(s, deformed_);
    face = closest_point(s, point, 1e9).triangle;
  }
  const std::vector<int> c = contact_set(point, face);
  local_model(c, u_, loads_, out.local);
  out.local.time = t;
  out.local.sequence = sequence;
  if (out.surface.positions.size() != deformed_.size()) out.surface = rest_;
  set_positions(out.surface, deformed_);
  out.time = t;
}

}  // namespace beatsim::haptic
