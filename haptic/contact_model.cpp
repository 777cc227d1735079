#include "haptic/contact_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>

namespace beatsim::haptic {
namespace {

bool fill_paper_nodes(ContactModel& m) {
  const std::size_t n = m.paper_vertex.size();
  const int nv = m.surface.vertex_count();
  m.paper_nodes.resize(n);
  m.paper_normals.assign(n, Eigen::Vector3d::Zero());
  m.paper_face.assign(n, -1);
  m.paper_corner.assign(n, 0);
  std::vector<int> slot(static_cast<std::size_t>(nv), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int v = m.paper_vertex[i];
    if (v < 0 || v >= nv) return false;
    m.paper_nodes[i] = m.surface.positions[static_cast<std::size_t>(v)];
    slot[static_cast<std::size_t>(v)] = static_cast<int>(i);
  }
  for (int f = 0; f < m.surface.triangle_count(); ++f) {
    const Eigen::Vector3i& t = m.surface.triangles[static_cast<std::size_t>(f)];
    const Eigen::Vector3d area2 = (m.surface.positions[static_cast<std::size_t>(t[1])] -
                                   m.surface.positions[static_cast<std::size_t>(t[0])])
                                      .cross(m.surface.positions[static_cast<std::size_t>(t[2])] -
                                             m.surface.positions[static_cast<std::size_t>(t[0])]);
    for (int a = 0; a < 3; ++a) {
      const int i = slot[static_cast<std::size_t>(t[a])];
      if (i < 0) continue;
      m.paper_normals[static_cast<std::size_t>(i)] += area2;
      m.paper_face[static_cast<std::size_t>(i)] = f;
      m.paper_corner[static_cast<std::size_t>(i)] = a;
    }
  }
  for (auto& normal : m.paper_normals) {
    const double len = normal.norm();
    if (!(len > 0)) return false;  // a node on no face
    normal /= len;
  }
  return true;
}

}  // namespace

bool prepare_contact_model(ContactModel& m) {
  m.valid = false;
  const fem::LocalModel& l = m.local;
  if (l.count < 0 || l.count > fem::LocalModel::kMaxNodes) return false;
  const int n = 3 * l.count;
  m.local_slot.assign(m.surface.positions.size(), -1);
  for (int i = 0; i < l.count; ++i) {
    int v = -1;
    for (int j = 0; j < static_cast<int>(m.surface.node_ids.size()); ++j)
      if (m.surface.node_ids[j] == l.nodes[i]) v = j;
    if (v < 0) return false;
    m.local_slot[v] = i;
  }
  for (const auto& p : m.surface.positions)
    if (!p.allFinite()) return false;
  if (!std::isfinite(m.time)) return false;
  if (!fill_paper_nodes(m)) return false;
  if (m.roark_valid) {
    if (!std::isfinite(m.roark_compliance) || m.roark_compliance < 0) return false;
    if (!m.paper_roark_compliance.empty() && m.paper_roark_compliance.size() != m.paper_vertex.size())
      return false;
    for (double c : m.paper_roark_compliance)
      if (!std::isfinite(c) || c < 0) return false;
  }
  m.compliance.setZero();
  if (n == 0) {
    m.valid = true;
    return true;
  }
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, fem::LocalModel::kMaxDofs,
                              fem::LocalModel::kMaxDofs>;
  const Block K = l.stiffness.topLeftCorner(n, n);
  if (!K.allFinite() || !l.u0.head(n).allFinite() || !l.f0.head(n).allFinite()) return false;
  const double scale = K.cwiseAbs().maxCoeff();
  if (!(scale > 0) || (K - K.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  Eigen::LLT<Block> llt(K);
  if (llt.info() != Eigen::Success) return false;
  const Block C = llt.solve(Block::Identity(n, n));
  if (!C.allFinite()) return false;
  m.compliance.topLeftCorner(n, n) = 0.5 * (C + C.transpose());
  m.valid = true;
  return true;
}

PointLaw point_law(const ContactModel& m, int face, const Eigen::Vector3d& w) {
  PointLaw law;
  const Eigen::Vector3i& t = m.surface.triangles[face];
  const int n = 3 * m.local.count;
  for (int a = 0; a < 3; ++a) {
    law.point += w[a] * m.surface.positions[t[a]];
    const int sa = m.local_slot[t[a]];
    if (sa < 0) continue;
    ++law.covered;
    law.unloaded.noalias() += w[a] * (m.compliance.block(3 * sa, 0, 3, n) * m.local.f0.head(n));
    for (int b = 0; b < 3; ++b) {
      const int sb = m.local_slot[t[b]];
      if (sb >= 0) law.compliance += w[a] * w[b] * m.compliance.block<3, 3>(3 * sa, 3 * sb);
    }
  }
  return law;
}

}  // namespace beatsim::haptic
