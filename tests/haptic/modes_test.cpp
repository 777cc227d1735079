// The servo pipeline's run-time switches (haptic/modes.hpp): the paper's collision with its
// nodal-interpolated force, the Roark force against eq. 4.1 (fem::roark_*), and switches during
// contact that neither kick the stylus nor unseat the proxy. Deterministic (no clock, no threads).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fem/roark.hpp"
#include "haptic/collision_paper.hpp"
#include "haptic/pipeline.hpp"
#include "test_surfaces.hpp"

namespace beatsim::haptic {
namespace {

constexpr double kPeriod = 1e-3;

// A flat plate z = 0 (pitch 5 mm) with the every-other-vertex lattice (pitch 10 mm) as the
// paper's nodes and made-up Roark compliances: 0.2 mm/N at the contact point, 0.5 + 0.1 i per node.
ContactModel plate_model() {
  ContactModel m = test::plane_model(test::plane(10, 5.0));
  const Surface& s = m.surface;
  for (int v = 0; v < s.vertex_count(); ++v) {
    const Eigen::Vector3d& p = s.positions[static_cast<std::size_t>(v)];
    if (std::lround(p.x() / 5) % 2 == 0 && std::lround(p.y() / 5) % 2 == 0) m.paper_vertex.push_back(v);
  }
  m.roark_valid = true;
  m.roark_compliance = 0.2;
  for (std::size_t i = 0; i < m.paper_vertex.size(); ++i)
    m.paper_roark_compliance.push_back(0.5 + 0.1 * static_cast<double>(i));
  EXPECT_TRUE(prepare_contact_model(m));
  return m;
}

PipelineConfig config(CollisionMode c, ForceSource f) {
  PipelineConfig pc;
  pc.collision = c;
  pc.force_source = f;
  pc.paper_eps = 0.3;
  pc.safety.ramp_in_time = 0;
  return pc;
}

// Enters from 1 mm above at (x, y) and holds depth d for n ticks; returns the last sample.
HapticSample press(HapticPipeline& p, const ContactModel& m, double x, double y, double d, int n = 20,
                   double t0 = 0) {
  p.step(t0, {x, y, 1}, &m);
  HapticSample s;
  for (int k = 1; k <= n; ++k) s = p.step(t0 + k * kPeriod, {x, y, -d}, &m);
  return s;
}

TEST(Modes, ParseAndName) {
  EXPECT_EQ(parse_collision("paper"), CollisionMode::paper);
  EXPECT_EQ(parse_force_source("roark"), ForceSource::roark);
  EXPECT_STREQ(to_string(CollisionMode::robust), "robust");
  EXPECT_STREQ(to_string(ForceSource::fem), "fem");
  try {
    parse_collision("gjk");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--collision 'gjk'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_force_source("sofa"), std::invalid_argument);
}

TEST(Modes, ContactModelCarriesThePapersNodes) {
  const ContactModel m = plate_model();
  ASSERT_EQ(m.paper_nodes.size(), 25u);  // 5 x 5 of the 11 x 11 vertices
  for (std::size_t i = 0; i < m.paper_nodes.size(); ++i) {
    EXPECT_EQ(m.paper_nodes[i], m.surface.positions[static_cast<std::size_t>(m.paper_vertex[i])]);
    EXPECT_NEAR(m.paper_normals[i].z(), 1, 1e-12);
    const Eigen::Vector3i& f = m.surface.triangles[static_cast<std::size_t>(m.paper_face[i])];
    EXPECT_EQ(f[m.paper_corner[i]], m.paper_vertex[i]);
  }
  ContactModel bad = m;
  bad.paper_vertex.push_back(10000);
  EXPECT_FALSE(prepare_contact_model(bad));
  bad = m;
  bad.paper_roark_compliance[3] = std::nan("");
  EXPECT_FALSE(prepare_contact_model(bad));
}

// Step 4 of the paper: the force at each of the three nodes for the stylus's depth (coupling k in
// series with the node's compliance c_i: k d / (1 + k c_i), along the plate's normal +z),
// interpolated by the paper's test itself (paper_collision with those nodal forces).
TEST(Modes, PaperCollisionGivesTheNodalInterpolatedForce) {
  const ContactModel m = plate_model();
  // The FEM's nodal compliances, from an independent inverse of the local stiffness.
  const int n = 3 * m.local.count;
  const Eigen::MatrixXd C = Eigen::MatrixXd(m.local.stiffness.topLeftCorner(n, n)).inverse();
  for (ForceSource source : {ForceSource::roark, ForceSource::fem}) {
    HapticPipeline p(phantom_premium_15a_limits(), config(CollisionMode::paper, source), kPeriod);
    const double k = p.renderer().coupling_stiffness();
    const double x = 3, y = 4, d = 0.2;
    const HapticSample s = press(p, m, x, y, d);
    const PaperContact geometry = paper_collision(m.paper_nodes, {}, {x, y, -d}, 0.3);
    ASSERT_TRUE(geometry.contact);
    std::vector<Eigen::Vector3d> nodal(m.paper_nodes.size(), Eigen::Vector3d::Zero());
    for (int node : geometry.nodes) {
      double c = 0;
      if (source == ForceSource::roark) {
        c = m.paper_roark_compliance[static_cast<std::size_t>(node)];
      } else {
        const int mesh_node =
            m.surface.node_ids[static_cast<std::size_t>(m.paper_vertex[static_cast<std::size_t>(node)])];
        for (int i = 0; i < m.local.count; ++i)
          if (m.local.nodes[i] == mesh_node) c = C(3 * i + 2, 3 * i + 2);
      }
      nodal[static_cast<std::size_t>(node)] = {0, 0, k * d / (1 + k * c)};
    }
    const PaperContact expected = paper_collision(m.paper_nodes, nodal, {x, y, -d}, 0.3);
    EXPECT_TRUE(s.contact);
    EXPECT_EQ(s.collision, CollisionMode::paper);
    EXPECT_EQ(s.force_source, source);
    EXPECT_GT(expected.force.z(), 0.05);
    EXPECT_NEAR((s.requested - expected.force).norm(), 0, 1e-12 * expected.force.norm()) << to_string(source);
    EXPECT_NEAR(s.depth, d, 1e-12);
    // Its proxy: the interpolated node position, on the plate.
    EXPECT_NEAR(s.proxy.z(), 0, 1e-12);
    EXPECT_NEAR((s.proxy.head<2>() - Eigen::Vector2d(x, y)).norm(), 0, 1e-9);
  }
  // Far outside the nodes the paper's test finds nothing: no force.
  HapticPipeline p(phantom_premium_15a_limits(), config(CollisionMode::paper, ForceSource::roark), kPeriod);
  const HapticSample out = press(p, m, 60, 0, 0.2);
  EXPECT_FALSE(out.contact);
  EXPECT_EQ(out.requested, Eigen::Vector3d::Zero());
}

// Roark: the plate's deflection y = d - F / k_c (the coupling takes the rest of the depth) and the
// force F must satisfy paper eq. 4.1 at the contact point's radius p.
TEST(Modes, RoarkForceIsEquation41AtTheContactPoint) {
  const fem::Plate plate{27.2, 0.45, 39.0, 1.6};
  for (const double x : {0.0, 12.0, 20.0}) {
    ContactModel m = plate_model();
    const double y0 = 3, p_radius = std::hypot(x, y0);
    m.roark_compliance = fem::roark_deflection_at_load(1.0, p_radius, plate);  // what the stage fills
    ASSERT_TRUE(prepare_contact_model(m));
    HapticPipeline p(phantom_premium_15a_limits(), config(CollisionMode::robust, ForceSource::roark),
                     kPeriod);
    const double k = p.renderer().coupling_stiffness(), d = 1.5;
    const HapticSample s = press(p, m, x, y0, d);
    ASSERT_TRUE(s.contact);
    EXPECT_EQ(s.force_source, ForceSource::roark);
    EXPECT_NEAR(s.requested.head<2>().norm(), 0, 1e-12);
    const double F = s.requested.z();
    const double y = d - F / k;
    EXPECT_GT(y, 0.1);
    EXPECT_NEAR(F, fem::roark_force_from_deflection(y, p_radius, plate), 1e-9 * F) << "x " << x;
  }
}

// Switches while pressed: the requested force cross-fades (no step beyond (F_new - F_old) over the
// ramp), the force sent stays within the safety rate limit, the new mode's force is reached, and
// the god object, updated all along, is still seated when the loop returns to it.
TEST(Modes, SwitchesDuringContactDoNotKick) {
  const ContactModel m = plate_model();
  PipelineConfig pc = config(CollisionMode::robust, ForceSource::fem);
  HapticPipeline p(phantom_premium_15a_limits(), pc, kPeriod);
  const double x = 3, y = 4, d = 0.25;
  HapticSample s = press(p, m, x, y, d, 200);
  ASSERT_TRUE(s.contact);
  const double ramp_ticks = pc.switch_ramp_time / kPeriod;
  double t = 200 * kPeriod;
  struct Phase {
    CollisionMode c;
    ForceSource f;
  };
  int switched = 0;
  for (const Phase& ph :
       {Phase{CollisionMode::robust, ForceSource::roark}, Phase{CollisionMode::paper, ForceSource::roark},
        Phase{CollisionMode::paper, ForceSource::fem}, Phase{CollisionMode::robust, ForceSource::fem}}) {
    // The steady force of the new mode, from a fresh pipeline started in it.
    HapticPipeline ref(phantom_premium_15a_limits(), config(ph.c, ph.f), kPeriod);
    const Eigen::Vector3d target = press(ref, m, x, y, d, 200).requested;
    const Eigen::Vector3d before = s.requested;
    p.set_collision(ph.c);
    p.set_force_source(ph.f);
    const double step_max = (target - before).norm() / ramp_ticks * 1.000001 + 1e-12;
    Eigen::Vector3d last_force = s.force, last_requested = s.requested;
    bool saw_switching = false;
    for (int k = 0; k < 150; ++k) {
      t += kPeriod;
      s = p.step(t, {x, y, -d}, &m);
      EXPECT_EQ(s.collision, ph.c);
      EXPECT_EQ(s.force_source, ph.f);
      EXPECT_TRUE(s.contact);  // re-seated: contact never drops at a switch
      EXPECT_LE((s.requested - last_requested).norm(), step_max) << "tick " << k;
      EXPECT_LE((s.force - last_force).norm(), pc.safety.rate_limit * kPeriod * (1 + 1e-9));
      saw_switching |= s.switching;
      last_force = s.force;
      last_requested = s.requested;
    }
    EXPECT_TRUE(saw_switching);
    EXPECT_FALSE(s.switching);
    EXPECT_NEAR((s.requested - target).norm(), 0, 1e-9 * target.norm());
    switched += (target - before).norm() > 0.05;  // the modes really differ here
  }
  EXPECT_GE(switched, 3);
}

// A mode the model cannot serve runs as the default, and the sample says so.
TEST(Modes, UnservableModeFallsBackAndSaysSo) {
  ContactModel m = plate_model();
  m.roark_valid = false;
  m.paper_vertex.clear();
  ASSERT_TRUE(prepare_contact_model(m));
  HapticPipeline p(phantom_premium_15a_limits(), config(CollisionMode::paper, ForceSource::roark), kPeriod);
  const HapticSample s = press(p, m, 3, 4, 0.5);
  EXPECT_EQ(s.collision, CollisionMode::robust);
  EXPECT_EQ(s.force_source, ForceSource::fem);
  EXPECT_TRUE(s.contact);
}

}  // namespace
}  // namespace beatsim::haptic
