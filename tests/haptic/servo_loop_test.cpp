// The real-time loop (short runs, robust properties only: zero allocations, counts, safety) and
// the coupled stability of the simulated PHANToM on the membrane (deterministic, simulated time).
#include <pthread.h>
#include <sched.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <thread>

#include "fem/roark.hpp"
#include "haptic/force_renderer.hpp"
#include "haptic/input_device.hpp"
#include "haptic/latest_value.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/scripted_device.hpp"
#include "haptic/servo_loop.hpp"
#include "haptic/simulated_phantom.hpp"
#include "haptic/synthetic_membrane.hpp"
#include "test_surfaces.hpp"
#include "tests/support/allocation_counter.hpp"

namespace beatsim::haptic {
namespace {

double roark_centre_stiffness() {
  const fem::Plate plate{27.2, 0.45, 39.0, 1.6};
  return fem::roark_force_from_deflection(1.0, 0.0, plate);
}

SyntheticMembrane membrane(RimMotion rim = [](const Eigen::Vector3d&, double) {
  return Eigen::Vector3d::Zero();
}) {
  return SyntheticMembrane({.centre_stiffness = roark_centre_stiffness()}, std::move(rim));
}

TEST(SyntheticMembrane, LocalModelEqualsAFullResolveAtEveryRefresh) {
  SyntheticMembrane m = membrane(beating_rim(39));
  ContactFeedback fb;
  fb.stylus = {3, 2, 1};
  ContactModel cm;
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0, 0.5);
  double worst = 0;
  for (int k = 0; k < 12; ++k) {
    const double t = k / 30.0;
    m.refresh(t, fb, k + 1, cm);
    ASSERT_TRUE(prepare_contact_model(cm));
    // Loads as the refresh saw them: the previous contact force on its face.
    std::vector<Eigen::Vector3d> loads(m.rest_surface().positions.size(), Eigen::Vector3d::Zero());
    if (fb.contact)
      for (int a = 0; a < 3; ++a) {
        const int v = m.rest_surface().triangles[fb.triangle][a];
        if (m.is_free(v)) loads[v] = fb.bary[a] * fb.force_on_tissue;
      }
    std::vector<int> c;
    for (int i = 0; i < cm.local.count; ++i) c.push_back(cm.local.nodes[i]);
    const int n = 3 * cm.local.count;
    fem::LocalModel::Vector u = cm.local.u0, f;
    for (int i = 0; i < n; ++i) u[i] += N(rng);
    cm.local.force(u, f);
    const Eigen::VectorXd ref = m.forces_with_prescribed(t, loads, c, u.head(n));
    worst = std::max(worst, (f.head(n) - ref).norm() / ref.norm());
    // Next refresh: a contact with a force, on a face near the stylus.
    fb.contact = true;
    fb.triangle = closest_point(cm.surface, fb.stylus, 1e9).triangle;
    fb.bary = Eigen::Vector3d(0.2, 0.5, 0.3);
    fb.force_on_tissue = Eigen::Vector3d(0.05 * k, 0, -0.3 - 0.1 * k);
  }
  std::printf("local model vs full re-solve: worst relative error %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Multirate, FeedingTheContactLoadBackLeavesTheRenderedForceUnchanged) {
  // AH98: the 30 Hz solve re-linearises the linear model at the stylus's own load; the law the
  // haptic loop renders must not change, wherever on the face the stylus is.
  SyntheticMembrane m = membrane();
  ContactModel before, after;
  ContactFeedback fb;
  fb.stylus = {5, 2, 0};
  m.refresh(0, fb, 1, before);
  ASSERT_TRUE(prepare_contact_model(before));
  ForceRenderer r(phantom_premium_15a_limits(), {.coupling_stiffness = 3.0, .blend_time = 0});
  GodObject g;
  g.update(before.surface, {5, 2, 2});
  const Eigen::Vector3d x(5, 2, -1.5);
  const Contact c = g.update(before.surface, x);
  ASSERT_TRUE(c.active);
  const Eigen::Vector3d F = r.render(before, c, x, 0).device_force;
  ASSERT_GT(F.norm(), 0.1);
  fb.contact = true;
  fb.triangle = c.triangle;
  fb.bary = c.bary;
  fb.force_on_tissue = -F;
  m.refresh(0, fb, 2, after);
  ASSERT_TRUE(prepare_contact_model(after));
  double worst = 0;
  for (const Eigen::Vector3d& w : {c.bary, Eigen::Vector3d(0.6, 0.3, 0.1), Eigen::Vector3d(0.1, 0.1, 0.8)}) {
    Contact cw = c;
    cw.bary = w;
    const Eigen::Vector3d F0 = r.render(before, cw, x, 0).device_force;
    const Eigen::Vector3d F1 = r.render(after, cw, x, 0).device_force;
    worst = std::max(worst, (F1 - F0).norm() / F0.norm());
  }
  EXPECT_LT(worst, 1e-9);
  // The surface did move under the load: the test is not trivially satisfied.
  EXPECT_GT((point_law(after, c.triangle, c.bary).point - point_law(before, c.triangle, c.bary).point).norm(),
            0.5);
}

// The coupled multirate system in simulated time: phantom + hand, 1 kHz pipeline, 30 Hz
// refresh of the membrane with the contact load (as the session does, without threads).
struct PressRun {
  double work = 0;        // N mm done by the device on the stylus
  double hold_std = 0;    // mm, stylus z spread over the last 0.5 s of the hold
  double hold_force = 0;  // N, mean |force| in that window
  double peak_force = 0;
  bool ended_free = false;
};

PressRun press_and_release(double coupling, double device_damping) {
  SyntheticMembrane m = membrane();
  const double period = 1e-3;
  auto target = [](double t) {
    const double z = t < 1 ? 5 - 9 * t : (t < 3 ? -4 : (t < 4 ? -4 + 9 * (t - 3) : 5));
    return Eigen::Vector3d(4, 3, z);
  };
  PhantomParameters pp;
  pp.damping = device_damping;
  SimulatedPhantom dev(target, period, pp);
  dev.open();
  PipelineConfig pc;
  pc.render.coupling_stiffness = coupling;
  pc.safety.ramp_in_time = 0.05;
  DeviceLimits limits = dev.limits();
  limits.max_stiffness = 1e9;  // the test sets the coupling itself
  HapticPipeline p(limits, pc, period);
  ContactModel models[2];
  int cur = 0;
  m.refresh(0, p.feedback(), 1, models[cur]);
  EXPECT_TRUE(prepare_contact_model(models[cur]));
  PressRun r;
  std::vector<double> z;
  double fsum = 0;
  DeviceState st;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * period;
    if (i > 0 && i % 33 == 0) {
      const int next = 1 - cur;
      m.refresh(t, p.feedback(), static_cast<std::uint64_t>(i), models[next]);
      EXPECT_TRUE(prepare_contact_model(models[next]));
      p.capture(&models[cur]);
      p.refresh(models[next], t);
      cur = next;
    }
    dev.read(st);
    const HapticSample s = p.step(t, st.position, &models[cur]);
    dev.write_force(s.force);
    r.peak_force = std::max(r.peak_force, s.force.norm());
    if (t >= 2.5 && t < 3) {
      z.push_back(dev.true_position().z());
      fsum += s.force.norm();
    }
  }
  double mean = 0;
  for (double v : z) mean += v / static_cast<double>(z.size());
  for (double v : z) r.hold_std += (v - mean) * (v - mean) / static_cast<double>(z.size());
  r.hold_std = std::sqrt(r.hold_std);
  r.hold_force = fsum / static_cast<double>(z.size());
  r.work = dev.device_work();
  r.ended_free = !p.contact().active;
  return r;
}

TEST(Stability, PhantomPressingTheMembraneIsStableAndPassive) {
  const PressRun r = press_and_release(3.5, 0.002);
  std::printf("press/release: device work %.4f mJ, hold spread %.4f mm, hold force %.3f N, peak %.3f N\n",
              r.work, r.hold_std, r.hold_force, r.peak_force);
  EXPECT_TRUE(r.ended_free);
  EXPECT_GT(r.hold_force, 0.3);  // it really pressed
  EXPECT_LT(r.hold_std, 0.02);   // no sustained oscillation while holding
  // Over a closed press-release cycle a passive rendering does no net work on the stylus.
  EXPECT_LT(r.work, 0.05);
}

TEST(Stability, TheEnergyMeasureDetectsAnActiveRendering) {
  // Control: a coupling far above the device's stable stiffness, no device damping. The same
  // measures must flag it (this is why the renderer clamps k_c to the device limit).
  const PressRun r = press_and_release(40, 0.0);
  std::printf("unstable control: device work %.4f mJ, hold spread %.4f mm\n", r.work, r.hold_std);
  EXPECT_TRUE(r.hold_std > 0.02 || r.work > 0.05);
}

TEST(ServoLoop, RealTimeRunAllocatesNothingAndCountsTicks) {
  SyntheticMembrane m = membrane(beating_rim(39));
  const Surface& s = m.rest_surface();
  ContactModel initial;
  m.refresh(0, ContactFeedback{}, 1, initial);
  ASSERT_TRUE(prepare_contact_model(initial));
  LatestValue<ContactModel> models(initial);
  LatestValue<ContactFeedback> feedback;
  models.publish(initial);
  ScriptedDevice dev([](double t) { return Eigen::Vector3d(2, 1, 3 - 4 * std::min(t, 1.0)); }, 1e-3,
                     phantom_premium_15a_limits(), 4000);
  HapticPipeline p(dev.limits(), {}, 1e-3);
  ServoConfig sc;
  sc.log_capacity = 4096;
  sc.epoch = monotonic_seconds();
  ServoLoop loop(dev, p, models, sc, &feedback);
  std::atomic<bool> stop{false};
  std::thread producer([&] {  // the 30 Hz solve, publishing while the loop runs
    std::uint64_t seq = 2;
    while (!stop) {
      ContactModel& back = models.back();
      const double t = monotonic_seconds() - sc.epoch;
      m.refresh(t, feedback.take() ? feedback.current() : feedback.current(), seq++, back);
      if (prepare_contact_model(back)) models.publish();
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  });
  (void)s;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // every buffer sized
  beatsim::test::AllocationCounts allocs;
  {
    const beatsim::test::AllocationScope counting;  // every allocation path, this thread
    loop.run(1.5);
    allocs = counting.counts();
  }
  stop = true;
  producer.join();
  const TimingStats st = loop.stats();
  std::printf("1.5 s loop: %llu ticks, late %llu, missed %llu, compute p50 %.1f us p99.9 %.1f us, %s\n",
              static_cast<unsigned long long>(st.ticks_total), static_cast<unsigned long long>(st.ticks_late),
              static_cast<unsigned long long>(st.ticks_missed), st.compute_us_p50, st.compute_us_p999,
              st.scheduling.c_str());
  EXPECT_EQ(allocs.allocations(), 0u) << beatsim::test::describe(allocs);
  EXPECT_EQ(st.ticks_total + st.deadlines_skipped, 1500u);
  EXPECT_GT(st.ticks_total, 1000u);
  EXPECT_GT(st.model_refreshes, 10u);
  std::size_t logged = 0;
  bool contact = false;
  loop.log().drain([&](const HapticSample& x) {
    ++logged;
    contact |= x.contact;
    EXPECT_TRUE(x.force.allFinite());
    EXPECT_LE(x.force.norm(), dev.limits().peak_force + 1e-12);
  });
  EXPECT_EQ(logged, st.ticks_total);
  EXPECT_TRUE(contact);
  EXPECT_EQ(dev.forces().size(), st.ticks_total + 1);  // every tick, and the final zero
}

TEST(ServoLoop, WatchdogZeroesTheForceWhenUpdatesStop) {
  SyntheticMembrane m = membrane();
  ContactModel initial;
  m.refresh(0, ContactFeedback{}, 1, initial);
  ASSERT_TRUE(prepare_contact_model(initial));
  LatestValue<ContactModel> models(initial);
  ServoConfig sc;
  sc.epoch = monotonic_seconds();
  models.publish(initial);  // stamped t = 0, never refreshed: stale after 0.2 s
  ScriptedDevice dev([](double) { return Eigen::Vector3d(0, 0, -2); }, 1e-3);
  PipelineConfig pc;
  pc.safety.ramp_in_time = 0.05;
  HapticPipeline p(dev.limits(), pc, 1e-3);
  ServoLoop loop(dev, p, models, sc);
  loop.run(0.6);
  double before = 0;
  std::vector<std::pair<double, double>> f;
  loop.log().drain([&](const HapticSample& x) { f.emplace_back(x.time, x.force.norm()); });
  for (const auto& [t, v] : f)
    if (t > 0.12 && t < 0.19) before = std::max(before, v);
  EXPECT_GT(before, 0.3);
  for (const auto& [t, v] : f)
    if (t > 0.2 + 0.05 + 0.002) {
      EXPECT_EQ(v, 0) << "t = " << t;
    }
  EXPECT_EQ(loop.stats().watchdog_trips, 1u);
}

TEST(InputDevice, PoseWrittenFromAnotherThreadIsSeenByTheLoopWithoutAllocating) {
  SyntheticMembrane m = membrane();
  ContactModel initial;
  m.refresh(0, ContactFeedback{}, 1, initial);
  ASSERT_TRUE(prepare_contact_model(initial));
  LatestValue<ContactModel> models(initial);
  models.publish(initial);
  InputDevice dev(1e-3);
  dev.set_pose({2, 1, 5});
  HapticPipeline p(dev.limits(), {}, 1e-3);
  ServoConfig sc;
  sc.log_capacity = 2048;
  sc.epoch = monotonic_seconds();
  ServoLoop loop(dev, p, models, sc);
  std::atomic<bool> stop{false};
  std::atomic<int> writes{0};
  // The viewer's UI thread: the stylus goes 2 mm into the membrane at 100 Hz, with a marker x.
  std::thread writer([&] {
    for (int k = 0; !stop; ++k) {
      const double z = k < 20 ? 5 - 0.35 * k : -2;
      dev.set_pose({2 + 1e-3 * (k % 7), 1, z}, k % 2);
      dev.set_pose({0, 0, std::numeric_limits<double>::quiet_NaN()});  // ignored
      ++writes;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  dev.open();
  beatsim::test::AllocationCounts allocs;
  {
    const beatsim::test::AllocationScope counting;  // every allocation path, this thread
    loop.run(0.8);
    allocs = counting.counts();
  }
  stop = true;
  writer.join();
  EXPECT_EQ(allocs.allocations(), 0u) << beatsim::test::describe(allocs);
  EXPECT_GT(writes.load(), 40);
  std::set<long> markers;
  bool pressed = false, contact = false;
  loop.log().drain([&](const HapticSample& x) {
    ASSERT_TRUE(x.stylus.allFinite());
    markers.insert(std::lround((x.stylus.x() - 2) * 1e3));
    pressed |= x.stylus.z() < -1.9;
    contact |= x.contact;
  });
  EXPECT_GE(markers.size(), 5u);  // many distinct poses reached the loop
  EXPECT_TRUE(pressed);
  EXPECT_TRUE(contact);
  // The last commanded force is readable from the viewer side: it pushes the stylus out (+z)
  // during the run; close() then sends zero.
  const InputDevice::ForceReading before_close = dev.commanded_force();
  EXPECT_EQ(before_close.count, loop.ticks() + 1);  // every tick and the loop's final zero
  dev.close();
  EXPECT_EQ(dev.commanded_force().force.norm(), 0.0);
}

// A real 1.5 s loop whose modes are switched from another thread while the stylus presses: no
// allocation, every switch shows in the log at about the time it was made, the force sent never
// steps beyond the safety rate limit, and contact holds through all of them.
TEST(ServoLoop, SwitchesModesMidRunWithoutAllocatingOrKicking) {
  ContactModel base = test::plane_model(test::plane(10, 5.0));
  for (int v = 0; v < base.surface.vertex_count(); ++v) {
    const Eigen::Vector3d& q = base.surface.positions[static_cast<std::size_t>(v)];
    if (std::lround(q.x() / 5) % 2 == 0 && std::lround(q.y() / 5) % 2 == 0) base.paper_vertex.push_back(v);
  }
  base.roark_valid = true;
  base.roark_compliance = fem::roark_deflection_at_load(1.0, 5.0, fem::Plate{});
  ASSERT_TRUE(prepare_contact_model(base));
  LatestValue<ContactModel> models(base);
  models.publish(base);
  // From 2 mm above to 0.3 mm deep at (3, 4) in 0.2 s, then held.
  ScriptedDevice dev([](double t) { return Eigen::Vector3d(3, 4, 2 - 11.5 * std::min(t, 0.2)); }, 1e-3,
                     phantom_premium_15a_limits(), 4000);
  PipelineConfig pc;
  pc.paper_eps = 0.3;
  HapticPipeline p(dev.limits(), pc, 1e-3);
  ServoConfig sc;
  sc.log_capacity = 4096;
  sc.epoch = monotonic_seconds();
  ServoLoop loop(dev, p, models, sc);
  std::atomic<bool> stop{false};
  std::thread producer([&] {  // the 30 Hz refresh: the same plate, newly stamped
    while (!stop) {
      ContactModel& back = models.back();
      back = base;
      back.time = monotonic_seconds() - sc.epoch;
      if (prepare_contact_model(back)) models.publish();
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  });
  struct Switch {
    double t;
    CollisionMode c;
    ForceSource f;
  };
  const std::vector<Switch> plan{{0.6, CollisionMode::robust, ForceSource::roark},
                                 {0.9, CollisionMode::paper, ForceSource::roark},
                                 {1.2, CollisionMode::robust, ForceSource::fem}};
  std::thread switcher([&] {  // the viewer's keys
    for (const Switch& w : plan) {
      while (!stop && monotonic_seconds() - sc.epoch < w.t)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      p.set_collision(w.c);
      p.set_force_source(w.f);
    }
  });
  dev.open();
  beatsim::test::AllocationCounts allocs;
  {
    const beatsim::test::AllocationScope counting;  // every allocation path, this thread
    loop.run(1.5);
    allocs = counting.counts();
  }
  stop = true;
  producer.join();
  switcher.join();
  EXPECT_EQ(allocs.allocations(), 0u) << beatsim::test::describe(allocs);
  std::vector<HapticSample> log;
  loop.log().drain([&](const HapticSample& x) { log.push_back(x); });
  ASSERT_GT(log.size(), 1000u);
  std::vector<double> switch_times;
  double step_excess = 0;
  bool contact_held = true;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const HapticSample &a = log[i - 1], &b = log[i];
    if (a.collision != b.collision || a.force_source != b.force_source) switch_times.push_back(b.time);
    step_excess = std::max(
        step_excess, (b.force - a.force).norm() - pc.safety.rate_limit * (b.time - a.time) * (1 + 1e-9));
    if (b.time > 0.3) contact_held &= b.contact;
  }
  ASSERT_EQ(switch_times.size(), plan.size());
  for (std::size_t k = 0; k < plan.size(); ++k) {
    EXPECT_GE(switch_times[k], plan[k].t - 1e-3);
    EXPECT_LT(switch_times[k], plan[k].t + 0.1);  // the switcher's sleep on a loaded machine
  }
  EXPECT_EQ(log.back().collision, CollisionMode::robust);
  EXPECT_EQ(log.back().force_source, ForceSource::fem);
  EXPECT_LE(step_excess, 1e-12);
  EXPECT_TRUE(contact_held);
}

TEST(InputDevice, ClampsToTheWorkspace) {
  DeviceLimits lim = phantom_premium_15a_limits();
  InputDevice dev(1e-3, lim);
  dev.open();
  dev.set_pose(Eigen::Vector3d(1e4, 0, 0));
  DeviceState st;
  dev.read(st);
  EXPECT_DOUBLE_EQ(st.position.x(), lim.workspace.max().x());
  dev.write_force({0, 0, 1});
  const InputDevice::ForceReading r = dev.commanded_force();
  EXPECT_DOUBLE_EQ(r.force.z(), 1.0);
  EXPECT_EQ(r.count, 1u);
}

}  // namespace
}  // namespace beatsim::haptic
