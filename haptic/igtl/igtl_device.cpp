#include "haptic/igtl/igtl_device.hpp"

#include <arpa/inet.h>

#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "haptic/igtl/server.hpp"

namespace beatsim::igtl {

namespace {
double steady_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

IgtlDevice::IgtlDevice(Server& server, IgtlDeviceConfig config)
    : server_(server), config_(std::move(config)) {
  const std::string peer = config_.peer == "localhost" ? "127.0.0.1" : config_.peer;
  in_addr a{};
  if (inet_pton(AF_INET, peer.c_str(), &a) != 1)
    throw std::invalid_argument("--igtl-peer '" + config_.peer + "' is not an IPv4 address (e.g. 127.0.0.1)");
  peer_ = a.s_addr;
  if (config_.name.empty() || config_.name.size() > 20)
    throw std::invalid_argument(
        "--device igtl:NAME: NAME must have 1 to 20 characters (an OpenIGTLink device name)");
  if (!(config_.timeout > 0 && config_.ramp_time >= 0 && config_.force_rate > 0))
    throw std::invalid_argument("igtl device: timeout and force rate must be positive");
  if (!config_.limits.workspace.isEmpty()) last_.position = config_.limits.workspace.center();
  force_.publish(Eigen::Vector3d::Zero());
}

IgtlDevice::~IgtlDevice() { server_.detach(this); }

void IgtlDevice::open() {
  opened_ = steady_now();
  age_ = std::numeric_limits<double>::infinity();
  gain_ = 0;
  last_write_ = -1;
  last_.time = 0;
  server_.attach(this);
  open_ = true;
}

void IgtlDevice::close() {
  if (!open_) return;
  force_.publish(Eigen::Vector3d::Zero());
  server_.detach(this);
  open_ = false;
}

void IgtlDevice::on_pose(const float (&m)[4][4], double steady_s) {
  if (steady_s < opened_) return;  // called only while attached, i.e. between open() and close()
  Eigen::Matrix3d r;
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    p[i] = m[i][3];
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  }
  if (!r.allFinite() || !p.allFinite()) return;  // a non-finite pose is ignored, the last one kept
  // Nearest rotation (polar decomposition): R = U V^T, with det +1.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) *= -1;
  const Eigen::Matrix3d rot = u * svd.matrixV().transpose();
  Pose& pose = pose_.back();
  const auto& ws = config_.limits.workspace;
  pose.position = ws.isEmpty() ? p : p.cwiseMax(ws.min()).cwiseMin(ws.max());
  pose.orientation = Eigen::Quaterniond(rot).normalized();
  pose.steady = steady_s;
  pose_.publish();
  poses_.fetch_add(1, std::memory_order_relaxed);
}

Eigen::Vector3d IgtlDevice::force_to_send() {
  force_.take();
  return force_.current();
}

void IgtlDevice::read(haptic::DeviceState& state) {
  if (pose_.take()) {
    const Pose& p = pose_.current();
    last_.position = p.position;
    last_.orientation = p.orientation;
    last_.time = p.steady - opened_;
  }
  const double received = pose_.current().steady;
  age_ = received >= opened_ ? steady_now() - received : std::numeric_limits<double>::infinity();
  state = last_;
}

void IgtlDevice::write_force(const Eigen::Vector3d& force) {
  // The device's own ramp: towards 0 while the stream is stale, back to 1 when it is fresh.
  const double now = steady_now();
  const double dt = last_write_ < 0 ? 0 : now - last_write_;
  last_write_ = now;
  const double step = config_.ramp_time > 0 ? dt / config_.ramp_time : 1.0;
  gain_ = stale() ? std::max(0.0, gain_ - step) : std::min(1.0, gain_ + step);
  force_.publish(force.allFinite() ? Eigen::Vector3d(gain_ * force) : Eigen::Vector3d::Zero());
}

}  // namespace beatsim::igtl
