// haptic/simulated_phantom.hpp
// A simulated PHANToM Premium 1.5A held by a hand, so that rendered forces really push back:
// the stylus is a point mass with viscous damping (the device's friction and amplifier damping),
// pulled by the hand, a spring-damper toward a scripted target, and pushed by the commanded force
// (saturated at the peak force like the amplifiers). It is integrated with semi-implicit Euler at
// the servo period on each write_force(), and read() reports the position quantised to the encoder
// resolution, as a real device does.
//
// Passivity of a sampled virtual wall needs b > K T / 2 (Colgate & Schenkelberg 1994, with b the
// physical damping, K the virtual stiffness, T the period); the default damping 0.002 N s/mm makes
// the published 3.5 N/mm stable at 1 kHz with margin.
#pragma once

#include "haptic/device.hpp"
#include "haptic/scripted_device.hpp"

namespace beatsim::haptic {

struct PhantomParameters {
  double mass = 0.075;          // kg, apparent tip mass (data sheet: < 75 g)
  double damping = 0.002;       // N s/mm, device damping
  double hand_stiffness = 0.4;  // N/mm, grip stiffness of a relaxed hand
  double hand_damping = 0.004;  // N s/mm
  DeviceLimits limits = phantom_premium_15a_limits();
};

class SimulatedPhantom final : public Device {
 public:
  // hand_target: where the hand pulls the stylus (world, mm) as a function of time; period in s.
  SimulatedPhantom(Trajectory hand_target, double period, PhantomParameters parameters = {});

  void open() override;
  void close() override;
  void read(DeviceState& state) override;
  void write_force(const Eigen::Vector3d& force) override;
  const DeviceLimits& limits() const override { return parameters_.limits; }
  std::string name() const override { return "phantom-sim"; }

  // Ground truth for tests: unquantised position (mm) and velocity (mm/s), the clock (s), and the
  // work (N mm = mJ) done on the stylus by the commanded device force since open().
  const Eigen::Vector3d& true_position() const { return x_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  double time() const { return time_; }
  double device_work() const { return work_; }
  // Kinetic energy of the stylus, N mm.
  double kinetic_energy() const { return 0.5 * parameters_.mass * 1e-3 * v_.squaredNorm(); }
  void set_state(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);

 private:
  Trajectory target_;
  double period_;
  PhantomParameters parameters_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_target_ = Eigen::Vector3d::Zero();
  double time_ = 0;
  double work_ = 0;
};

}  // namespace beatsim::haptic
