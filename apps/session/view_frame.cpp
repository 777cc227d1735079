#include "apps/session/view_frame.hpp"

#include <algorithm>

#include "fem/roark.hpp"
#include "haptic/collision_paper.hpp"

namespace beatsim::session {

fem::Plate plate_of(const mesh::Scene& s) { return roark_plate_of(s).plate; }

std::string loop_mode_text(const SessionSnapshot& s, const mesh::Scene& scene) {
  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  std::string text = s.collision == haptic::CollisionMode::paper
                         ? (membrane ? "paper collision (3 nearest of 47 nodes)"
                                     : "paper collision (3 nearest tracked points)")
                         : "robust collision (proxy)";
  text += " | ";
  text += s.force_source == haptic::ForceSource::roark ? roark_plate_of(scene).label : "FEM force";
  return text;
}

ViewFrame::ViewFrame(const mesh::TetMesh& m, const SessionSnapshot& s, const mesh::Scene& scene)
    : plate(plate_of(scene)), membrane(scene.kind == mesh::SceneKind::membrane) {
  const auto n = static_cast<Eigen::Index>(s.surface.size());
  rest.vertices.resize(n, 3);
  rest.triangles.resize(static_cast<Eigen::Index>(s.triangles.size()), 3);
  rest.mesh_nodes.assign(s.node_ids.begin(), s.node_ids.end());
  std::vector<int> vertex_of(static_cast<std::size_t>(m.node_count()), -1);
  for (Eigen::Index v = 0; v < n; ++v) {
    const int node = s.node_ids[static_cast<std::size_t>(v)];
    rest.vertices.row(v) = m.nodes.row(node);
    vertex_of[static_cast<std::size_t>(node)] = static_cast<int>(v);
  }
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    rest.triangles.row(static_cast<Eigen::Index>(f)) = s.triangles[f].transpose();
  auto vertices_of = [&](const char* set) {
    std::vector<int> out;
    if (m.node_sets.count(set))
      for (int node : m.node_sets.at(set))
        if (vertex_of[static_cast<std::size_t>(node)] >= 0)
          out.push_back(vertex_of[static_cast<std::size_t>(node)]);
    return out;
  };
  dot_vertex = vertices_of(membrane ? "dots" : "tracked");
  paper_vertex = dot_vertex;
  if (membrane) {
    std::vector<int> rim = vertices_of("rim");
    paper_vertex.insert(paper_vertex.end(), rim.begin(), rim.end());
  }
  positions = rest.vertices;
  magnitude = Eigen::VectorXd::Zero(n);
  dots.resize(static_cast<Eigen::Index>(dot_vertex.size()), 3);
  valid.assign(dot_vertex.size(), 1);
  paper_nodes.resize(paper_vertex.size());
}

render::ToolState ViewFrame::update(const SessionSnapshot& s, bool paper, bool roark) {
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    const Eigen::Vector3d& p = s.surface[static_cast<std::size_t>(v)];
    positions.row(v) = p.transpose();
    magnitude(v) = (p - rest.vertices.row(v).transpose()).norm();
  }
  if (!s.tracked.empty()) {
    // The tracker's own points and validity (vision drives the FEM).
    if (dots.rows() != static_cast<Eigen::Index>(s.tracked.size())) {
      dots.resize(static_cast<Eigen::Index>(s.tracked.size()), 3);
      valid.resize(s.tracked.size());
    }
    for (std::size_t i = 0; i < s.tracked.size(); ++i) {
      dots.row(static_cast<Eigen::Index>(i)) = s.tracked[i].transpose();
      valid[i] = i < s.tracked_valid.size() ? s.tracked_valid[i] : 0;
    }
  } else {
    for (std::size_t i = 0; i < dot_vertex.size(); ++i) {
      const auto d = static_cast<Eigen::Index>(i);
      dots.row(d) = positions.row(dot_vertex[i]);
      // No tracker (scripted motion): a dot under the instrument (within 4 mm in plan of the
      // tip: the shaft rises from there towards the cameras, at any depth) is marked lost, as
      // a tracker would lose it.
      valid[i] = (dots.row(d).head<2>() - s.stylus.head<2>().transpose()).norm() >= 4;
    }
  }
  render::ToolState tool{true, s.stylus, s.proxy, s.force, s.contact};
  if (paper) {
    for (std::size_t i = 0; i < paper_vertex.size(); ++i)
      paper_nodes[i] = positions.row(paper_vertex[i]).transpose();
    const haptic::PaperContact c = haptic::paper_collision(paper_nodes, {}, s.stylus, 0.05);
    tool.contact = c.contact;
    tool.proxy = s.stylus;
    if (c.contact) {
      tool.proxy.setZero();
      for (int k = 0; k < 3; ++k)
        tool.proxy += c.weights[k] * paper_nodes[static_cast<std::size_t>(c.nodes[k])];
    }
  }
  if (roark) {
    const double p = std::min(s.proxy.head<2>().norm(), 0.95 * plate.radius);
    tool.force_N = {0, 0,
                    s.contact ? fem::roark_force_from_deflection(std::max(0.0, s.depth), p, plate) : 0.0};
  }
  return tool;
}

}  // namespace beatsim::session
