#include "haptic/simulated_phantom.hpp"

#include <cmath>
#include <stdexcept>

namespace beatsim::haptic {

SimulatedPhantom::SimulatedPhantom(Trajectory hand_target, double period, PhantomParameters parameters)
    : target_(std::move(hand_target)), period_(period), parameters_(parameters) {
  if (!target_) throw std::invalid_argument("SimulatedPhantom: empty hand target");
  if (!(period > 0)) throw std::invalid_argument("SimulatedPhantom: period must be > 0");
  if (!(parameters_.mass > 0) || parameters_.damping < 0 || parameters_.hand_stiffness < 0 ||
      parameters_.hand_damping < 0)
    throw std::invalid_argument("SimulatedPhantom: mass must be > 0, damping and hand terms >= 0");
  x_ = target_(0);
  previous_target_ = x_;
}

void SimulatedPhantom::open() {
  time_ = 0;
  work_ = 0;
}
void SimulatedPhantom::close() {}

void SimulatedPhantom::set_state(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  x_ = position;
  v_ = velocity;
}

void SimulatedPhantom::read(DeviceState& state) {
  const double q = parameters_.limits.position_resolution;
  state.position = q > 0 ? Eigen::Vector3d((x_ / q).array().round() * q) : x_;
  state.time = time_;
}

void SimulatedPhantom::write_force(const Eigen::Vector3d& commanded) {
  Eigen::Vector3d force = commanded.allFinite() ? commanded : Eigen::Vector3d::Zero();
  const double peak = parameters_.limits.peak_force;
  if (peak > 0 && force.norm() > peak) force *= peak / force.norm();  // amplifier saturation
  const Eigen::Vector3d target = target_(time_ + period_);
  const Eigen::Vector3d target_velocity = (target - previous_target_) / period_;
  previous_target_ = target;
  const Eigen::Vector3d hand =
      parameters_.hand_stiffness * (target - x_) + parameters_.hand_damping * (target_velocity - v_);
  const Eigen::Vector3d total = force + hand - parameters_.damping * v_;
  // N / kg = m/s^2 = 1e3 mm/s^2. Semi-implicit (symplectic) Euler.
  v_ += (1e3 / parameters_.mass) * period_ * total;
  const Eigen::Vector3d step = period_ * v_;
  work_ += force.dot(step);
  x_ += step;
  time_ += period_;
}

}  // namespace beatsim::haptic
