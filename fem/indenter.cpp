#include "fem/indenter.hpp"

#include <stdexcept>
#include <string>

#include "fem/surface.hpp"

namespace beatsim::fem {

IndenterStiffness indenter_stiffness(const mesh::TetMesh& mesh, const mesh::Material& material,
                                     const Eigen::Vector2d& centre, double tip_radius) {
  if (!(tip_radius > 0)) throw std::invalid_argument("indenter: tip radius must be positive");
  const auto& clamp = mesh.node_sets.at("clamp");
  const auto& top = mesh.node_sets.at("top");
  IndenterStiffness out;
  const Eigen::Vector3d down(0, 0, -1);
  {  // uniform pressure, unit total force
    const FemModel model(mesh, material, Constraints{}.clamp(clamp));
    FemState s = model.make_state();
    const Eigen::VectorXd f = pressure_patch_load(mesh, top, centre, tip_radius, 1.0, down, &out.patch_area);
    model.solve(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.constrained_dofs().size())), f, s);
    const double w = displacement_at(mesh, s.u, Eigen::Vector3d(centre.x(), centre.y(), 0)).dot(down);
    if (!(w > 0)) throw std::runtime_error("indenter: the pressure patch does not deflect the load centre");
    out.pressure = 1.0 / w;
    out.u_pressure_unit = s.u;
  }
  {  // rigid tip, unit travel
    const std::vector<int> tip = nodes_within(mesh, top, centre, tip_radius * (1 + 1e-6));
    if (tip.empty()) throw std::invalid_argument("indenter: no top node under the tip");
    out.tip_nodes = static_cast<int>(tip.size());
    Constraints bc;
    bc.clamp(clamp);
    for (int n : tip) bc.prescribe(n, down);
    const FemModel model(mesh, material, bc);
    FemState s = model.make_state();
    model.solve(bc, s);
    double F = 0;
    for (int n : tip) F += s.reaction.segment<3>(3 * n).dot(down);
    out.rigid_tip = F;
  }
  return out;
}

}  // namespace beatsim::fem
