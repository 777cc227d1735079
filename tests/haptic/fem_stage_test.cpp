// The session's fem stage (apps/fem_stage.hpp): at every refresh, with the clamp moved by the
// scripted beat and the haptic contact load on its face, the local model's force equals a full
// FEM re-solve with the contact nodes prescribed, to 1e-6 relative.
#include <gtest/gtest.h>

#include <random>

#include "apps/fem_stage.hpp"
#include "fem/constraints.hpp"
#include "fem/model.hpp"
#include "haptic/contact_model.hpp"

namespace beatsim::haptic {
namespace {

TEST(FemStage, LocalModelEqualsAFullResolveAtEveryRefresh) {
  const mesh::Scene scene = mesh::load_scene("membrane", {"mesh.edge_length=8"});
  const RimMotion rim = beating_rim(scene.membrane.radius);
  app::FemMembraneStage stage(scene, rim, 6);
  const fem::FemModel& model = stage.model();
  const mesh::TetMesh& m = model.mesh();
  ContactFeedback fb;
  fb.stylus = {6, 4, 1};
  ContactModel out;
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 0.3);
  double worst = 0;
  for (int k = 0; k < 5; ++k) {
    const double t = 0.1 + k / 30.0;
    stage.refresh(t, fb, k + 1, out);
    ASSERT_TRUE(prepare_contact_model(out)) << "refresh " << k;
    const std::vector<int>& c = stage.contact();
    // Reference: clamp by the beat and c prescribed at perturbed displacements, the same loads
    // elsewhere; the force holding c = reaction + the load applied there.
    fem::Constraints cons;
    for (int node : m.set("clamp")) cons.prescribe(node, rim(m.nodes.row(node).transpose(), t));
    const int n = 3 * out.local.count;
    fem::LocalModel::Vector u = out.local.u0, f;
    for (int i = 0; i < n; ++i) u[i] += N(rng);
    for (int i = 0; i < out.local.count; ++i) cons.prescribe(c[i], u.segment<3>(3 * i));
    fem::FemModel full(m, scene.material, cons);
    fem::FemState st = full.make_state();
    Eigen::VectorXd loads = stage.loads();
    for (int node : c) loads.segment<3>(3 * node).setZero();  // prescribed: no load enters the solve there
    full.solve(cons.values(), loads, st);
    // With c prescribed (and no load left on it) the force that holds c there is its reaction.
    Eigen::VectorXd ref(n);
    for (int i = 0; i < out.local.count; ++i) ref.segment<3>(3 * i) = st.reaction.segment<3>(3 * c[i]);
    out.local.force(u, f);
    const double err = (f.head(n) - ref).norm() / ref.norm();
    worst = std::max(worst, err);
    // Next refresh: touching a face near the stylus with a force.
    fb.contact = true;
    fb.triangle = closest_point(out.surface, fb.stylus, 1e9).triangle;
    fb.bary = Eigen::Vector3d(0.3, 0.3, 0.4);
    fb.force_on_tissue = Eigen::Vector3d(0.05, -0.02, -0.4 - 0.2 * k);
  }
  std::printf("fem local model vs full re-solve: worst relative error %.3g (%d nodes)\n", worst,
              m.node_count());
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace beatsim::haptic
