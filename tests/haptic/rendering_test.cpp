// Latest-value slot, contact model, force rendering, safety and devices: deterministic, no clock.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <thread>
#include <tuple>

#include "haptic/force_renderer.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/safety.hpp"
#include "haptic/scripted_device.hpp"
#include "haptic/simulated_phantom.hpp"
#include "tests/haptic/test_surfaces.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::haptic {
namespace {

TEST(LatestValue, ConsumerNeverSeesATornValue) {
  struct Big {
    std::array<std::uint64_t, 64> v{};
  };
  LatestValue<Big> slot;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= 200000; ++i) {
      slot.back().v.fill(i);
      slot.publish();
    }
    done = true;
  });
  std::uint64_t last = 0, takes = 0;
  bool torn = false, backwards = false;
  while (!done || slot.has_new()) {
    if (!slot.take()) continue;
    ++takes;
    const Big& b = slot.current();
    for (auto x : b.v) torn |= x != b.v[0];
    backwards |= b.v[0] < last;
    last = b.v[0];
  }
  producer.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
  EXPECT_EQ(last, 200000u);
  EXPECT_GT(takes, 0u);
}

TEST(ContactModel, PointLawMatchesTheNodalLocalModel) {
  // A point force F at weights w loads the nodes with w_i F; the local model's nodal response
  // must move the point by C_eff F and produce exactly those nodal forces.
  const Surface s = test::plane();
  ContactModel m = test::plane_model(s);
  m.local.f0.setZero();
  ASSERT_TRUE(prepare_contact_model(m));
  const SurfacePoint q = closest_point(s, {1.2, 0.7, 1}, 10);
  const PointLaw law = point_law(m, q.triangle, q.bary);
  ASSERT_EQ(law.covered, 3);
  const Eigen::Vector3d F(0.1, -0.2, -1.0);
  fem::LocalModel::Vector load = fem::LocalModel::Vector::Zero();
  for (int a = 0; a < 3; ++a) load.segment<3>(3 * m.local_slot[s.triangles[q.triangle][a]]) = q.bary[a] * F;
  fem::LocalModel::Vector du = m.compliance * load, f;
  m.local.force(m.local.u0 + du, f);
  EXPECT_LT((f - load).norm(), 1e-12);
  Eigen::Vector3d point_motion = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a)
    point_motion += q.bary[a] * du.segment<3>(3 * m.local_slot[s.triangles[q.triangle][a]]);
  EXPECT_LT((point_motion - law.compliance * F).norm(), 1e-12);
}

TEST(ContactModel, RejectsNonFiniteOrIndefiniteModels) {
  const Surface s = test::plane();
  ContactModel m = test::plane_model(s);
  EXPECT_TRUE(prepare_contact_model(m));
  ContactModel bad = m;
  bad.local.stiffness(0, 0) = std::nan("");
  EXPECT_FALSE(prepare_contact_model(bad));
  bad = m;
  bad.local.stiffness(3, 3) = -5;
  EXPECT_FALSE(prepare_contact_model(bad));
  bad = m;
  bad.local.nodes[0] = 100000;
  EXPECT_FALSE(prepare_contact_model(bad));
}

TEST(ForceRenderer, CouplingNeverExceedsTheDeviceLimit) {
  DeviceLimits limits = phantom_premium_15a_limits();
  ForceRenderer r(limits, {.coupling_stiffness = 50, .blend_time = 0});
  EXPECT_EQ(r.coupling_stiffness(), limits.max_stiffness);
  // A rigid surface (no model nodes): the rendered stiffness is the coupling's.
  const Surface s = test::plane();
  ContactModel m;
  m.surface = s;
  ASSERT_TRUE(prepare_contact_model(m));
  GodObject g;
  g.update(s, {0.3, 0.2, 1});
  const Contact& c = g.update(s, {0.3, 0.2, -0.5});
  const RenderOutput out = r.render(m, c, {0.3, 0.2, -0.5}, 0);
  EXPECT_NEAR(out.device_force.z(), limits.max_stiffness * 0.5, 1e-12);
}

TEST(ForceRenderer, SeriesStiffnessOfCouplingAndTissue) {
  // Over a node (w = 1) with nodal stiffness k: F = k k_c / (k + k_c) * depth.
  const Surface s = test::plane();
  ContactModel m = test::plane_model(s, 0.5, 0.0);
  ASSERT_TRUE(prepare_contact_model(m));
  ForceRenderer r(phantom_premium_15a_limits(), {.coupling_stiffness = 2.0, .blend_time = 0});
  GodObject g;
  g.update(s, {0, 0, 1});
  const Contact& c = g.update(s, {0, 0, -2});
  const RenderOutput out = r.render(m, c, {0, 0, -2}, 0);
  EXPECT_NEAR(out.device_force.z(), 0.5 * 2.0 / 2.5 * 2, 1e-9);
  EXPECT_NEAR(out.device_force.head<2>().norm(), 0, 1e-12);
  // Stylus in front: no force, and never a pull.
  g.update(s, {0, 0, 0.1});
  EXPECT_EQ(r.render(m, g.contact(), {0, 0, 0.1}, 0).device_force.norm(), 0);
}

TEST(ForceRenderer, RefreshStepIsSpreadOverTheBlendTime) {
  // The surface jumps 1 mm down at a refresh; without blending the force steps, with it the
  // largest tick-to-tick change is about step / (blend_time / dt).
  const Surface s = test::plane();
  ContactModel a = test::plane_model(s, 0.5, 0.0);
  ASSERT_TRUE(prepare_contact_model(a));
  ContactModel b = a;
  std::vector<Eigen::Vector3d> moved = s.positions;
  for (auto& p : moved) p.z() -= 1;
  set_positions(b.surface, moved);
  ASSERT_TRUE(prepare_contact_model(b));
  auto largest_step = [&](double blend) {
    ForceRenderer r(phantom_premium_15a_limits(), {.coupling_stiffness = 2.0, .blend_time = blend});
    GodObject g;
    const Eigen::Vector3d x(0.5, 0.3, -2);
    g.update(a.surface, {0.5, 0.3, 1});
    g.update(a.surface, x);
    r.refresh(a, g.contact(), 0);
    const double initial = r.render(a, g.contact(), x, 0).device_force.z();
    double prev = initial, worst = 0;
    r.capture(&a, g.contact());
    r.refresh(b, g.contact(), 0.010);
    for (int i = 1; i <= 60; ++i) {
      const double t = 0.010 + i * 1e-3;
      const double f = r.render(b, g.update(b.surface, x), x, t).device_force.z();
      worst = std::max(worst, std::abs(f - prev));
      prev = f;
    }
    return std::make_tuple(worst, prev, std::abs(prev - initial));
  };
  const auto [stepped, end_stepped, jump] = largest_step(0);
  const auto [blended, end_blended, jump_blended] = largest_step(1.0 / 30);
  EXPECT_GT(jump, 0.3);  // the surface moved: the force must change
  EXPECT_NEAR(stepped, jump, 1e-9);
  EXPECT_NEAR(jump_blended, jump, 1e-9);
  EXPECT_LT(blended, 1.5 * jump / 33);
  EXPECT_NEAR(end_blended, end_stepped, 1e-9);  // same force once blended in
}

TEST(Safety, ClampsToPeakThenContinuousForce) {
  const DeviceLimits limits = phantom_premium_15a_limits();
  SafetyFilter f(limits, {.ramp_in_time = 0, .rate_limit = 1e6, .thermal_time = 1.0}, 1e-3);
  const Eigen::Vector3d big(0, 0, 20);
  EXPECT_NEAR(f.apply(big, 0).norm(), limits.peak_force, 1e-12);
  for (int i = 0; i < 3000; ++i) f.apply(big, 0);
  EXPECT_NEAR(f.apply(big, 0).norm(), limits.continuous_force, 1e-12);
}

TEST(Safety, RateLimitsTheChange) {
  SafetyFilter f(phantom_premium_15a_limits(), {.ramp_in_time = 0, .rate_limit = 200}, 1e-3);
  EXPECT_NEAR(f.apply({0, 0, 5}, 0).z(), 0.2, 1e-12);
  EXPECT_NEAR(f.apply({0, 0, 5}, 0).z(), 0.4, 1e-12);
}

TEST(Safety, RampsInAtStart) {
  SafetyFilter f(phantom_premium_15a_limits(), {.ramp_in_time = 0.5, .rate_limit = 1e6}, 1e-3);
  const Eigen::Vector3d req(0, 0, 1);
  EXPECT_NEAR(f.apply(req, 0).z(), 0.002, 1e-12);
  double last = 0;
  for (int i = 1; i < 600; ++i) {
    const double z = f.apply(req, 0).z();
    EXPECT_GE(z, last - 1e-15);
    last = z;
  }
  EXPECT_NEAR(last, 1, 1e-12);
}

TEST(Safety, WatchdogRampsToZeroWithin50msAndResumesCleanly) {
  SafetyFilter f(phantom_premium_15a_limits(), {.ramp_in_time = 0.2}, 1e-3);
  const Eigen::Vector3d req(0, 0, 1.3);  // within the continuous force
  for (int i = 0; i < 1000; ++i) f.apply(req, 0.01);
  ASSERT_NEAR(f.apply(req, 0.01).z(), 1.3, 1e-9);
  int ticks_to_zero = -1;
  double prev = 1.3, worst_step = 0;
  for (int i = 0; i < 100; ++i) {
    const double z = f.apply(req, 0.201 + i * 1e-3).z();
    worst_step = std::max(worst_step, std::abs(z - prev));
    prev = z;
    if (z == 0 && ticks_to_zero < 0) ticks_to_zero = i + 1;
  }
  EXPECT_TRUE(f.status().watchdog);
  EXPECT_GT(ticks_to_zero, 0);
  EXPECT_LE(ticks_to_zero, 50);
  EXPECT_LT(worst_step, 0.1);  // a ramp, not a cut
  // Updates resume: the force comes back smoothly, no jump.
  prev = 0;
  worst_step = 0;
  for (int i = 0; i < 400; ++i) {
    const double z = f.apply(req, 0.01).z();
    worst_step = std::max(worst_step, std::abs(z - prev));
    prev = z;
  }
  EXPECT_FALSE(f.status().watchdog);
  EXPECT_NEAR(prev, 1.3, 1e-9);
  EXPECT_LT(worst_step, 0.1);
  EXPECT_EQ(f.status().trips, 1u);
}

TEST(Safety, NonFiniteNeverReachesTheDevice) {
  SafetyFilter f(phantom_premium_15a_limits(), {.ramp_in_time = 0}, 1e-3);
  for (int i = 0; i < 100; ++i) f.apply({0, 0, 1}, 0);
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& bad : {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, inf, 1)}) {
    const Eigen::Vector3d out = f.apply(bad, 0);
    EXPECT_TRUE(out.allFinite());
  }
  EXPECT_TRUE(f.apply({0, 0, 1}, nan).allFinite());  // NaN age: stale, ramps down, finite
  EXPECT_EQ(f.status().nonfinite, 2u);
  // Through the whole pipeline: a NaN stylus position.
  const Surface s = test::plane();
  ContactModel m = test::plane_model(s);
  ASSERT_TRUE(prepare_contact_model(m));
  HapticPipeline p(phantom_premium_15a_limits(), {}, 1e-3);
  EXPECT_TRUE(p.step(0, {nan, 0, 0}, &m).force.allFinite());
}

TEST(Safety, AnInvalidFrameKeepsTheLastGoodModel) {
  const Surface s = test::plane();
  LatestValue<ContactModel> slot;
  ModelGate gate;
  ContactModel good = test::plane_model(s, 0.5, 0);
  good.local.sequence = 1;
  ASSERT_TRUE(gate.admit(true, good));
  slot.publish(good);
  ContactModel stiffer = test::plane_model(s, 5.0, 0);  // what an invalid frame would have produced
  stiffer.local.sequence = 2;
  if (gate.admit(false, stiffer)) slot.publish(stiffer);
  ContactModel broken = good;
  broken.local.sequence = 3;
  broken.local.f0[0] = std::nan("");
  if (gate.admit(true, broken)) slot.publish(broken);
  EXPECT_EQ(gate.rejected(), 2u);
  ASSERT_TRUE(slot.take());
  EXPECT_EQ(slot.current().local.sequence, 1u);
  EXPECT_FALSE(slot.has_new());
}

TEST(ScriptedDevice, FollowsACsvTrajectoryAndRecordsForces) {
  const auto dir = beatsim::test::scratch_dir("scripted_device");
  std::ofstream(dir / "t.csv") << "t,x,y,z\n0,0,0,10\n1,0,0,0\n";
  ScriptedDevice d(load_trajectory_csv(dir / "t.csv"), 1e-3);
  d.open();
  DeviceState st;
  for (int i = 0; i < 500; ++i) {
    d.read(st);
    d.write_force({0, 0, 0.001 * i});
  }
  d.read(st);
  EXPECT_NEAR(st.position.z(), 5, 1e-9);
  ASSERT_EQ(d.forces().size(), 500u);
  EXPECT_NEAR(d.forces()[499].force.z(), 0.499, 1e-12);
  std::ofstream(dir / "bad.csv") << "t,x,y,z\n0,0,0,10\n0,1,1\n";
  try {
    load_trajectory_csv(dir / "bad.csv");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
}

TEST(SimulatedPhantom, HandPullsTheStylusAndForcesPushBack) {
  SimulatedPhantom d([](double) { return Eigen::Vector3d(0, 0, -10); }, 1e-3);
  d.set_state({0, 0, 0}, Eigen::Vector3d::Zero());
  d.open();
  // A constant 2 N upward force against the 0.4 N/mm hand settles 5 mm above the target.
  for (int i = 0; i < 5000; ++i) d.write_force({0, 0, 2});
  EXPECT_NEAR(d.true_position().z(), -5, 1e-3);
  DeviceState st;
  d.read(st);
  EXPECT_NEAR(std::fmod(std::abs(st.position.z()) + 1e-9, 0.03), 0, 1e-6);  // quantised
  EXPECT_LE(std::abs(st.position.z() - d.true_position().z()), 0.015 + 1e-9);
}

}  // namespace
}  // namespace beatsim::haptic
