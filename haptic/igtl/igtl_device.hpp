// haptic/igtl/igtl_device.hpp
// A haptic::Device driven over OpenIGTLink: a tracker or a remote master connects to the
// session's igtl::Server as a client (as OpenIGTLink's TrackerClient does) and streams TRANSFORM
// messages with device name `name`; the translation (mm) is the master position and the rotation
// its orientation (projected onto the nearest rotation: some trackers send a slightly
// non-orthonormal matrix). Only messages from the `peer` address with that device name are taken;
// others are counted by the server and ignored.
//
// The force goes back to the client that sent the newest accepted pose, from the server's network
// thread at force_rate: as STRING "Force" "force_x_N=..;force_y_N=..;force_z_N=.." and as TRANSFORM
// "Force" whose translation is the force vector in N (identity rotation), the convention some
// haptic bridges use. A client that does not read loses those messages (counted), never the servo
// loop its tick.
//
// Staleness: DeviceState::time is the device clock (s since open()) at the receipt of the newest
// pose, so it stops advancing when the stream does; stream_age() is the age of that pose. When it
// exceeds `timeout` the device itself ramps the force it sends to zero over ramp_time (and back in
// when the stream resumes); a servo loop that takes the larger of the model age and stream_age()
// as the safety filter's age gets its watchdog ramp as well.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <atomic>
#include <cstdint>
#include <string>

#include "haptic/device.hpp"
#include "haptic/latest_value.hpp"

namespace beatsim::igtl {

class Server;

struct IgtlDeviceConfig {
  std::string name = "Tracker";    // TRANSFORM device name taken as the master pose
  std::string peer = "127.0.0.1";  // IPv4 address the stream is accepted from
  double timeout = 0.1;            // s, pose age after which the stream is stale
  double ramp_time = 0.04;         // s, full -> zero force once stale
  double force_rate = 100;         // Hz, force messages sent back to the client
  haptic::DeviceLimits limits = haptic::phantom_premium_15a_limits();
};

// What the server's network thread exchanges with a device (implemented by IgtlDevice).
class DeviceLink {
 public:
  virtual ~DeviceLink() = default;
  virtual const std::string& device_name() const = 0;
  virtual std::uint32_t peer_address() const = 0;  // IPv4, network byte order
  virtual double force_rate() const = 0;
  // Network thread: a pose accepted (4x4 row-major homogeneous matrix, mm), received at
  // `steady_s` (steady clock, s).
  virtual void on_pose(const float (&matrix)[4][4], double steady_s) = 0;
  // Network thread: the newest force to send back, N.
  virtual Eigen::Vector3d force_to_send() = 0;
};

class IgtlDevice final : public haptic::Device, private DeviceLink {
 public:
  // Throws std::invalid_argument for a peer that is not an IPv4 address, an empty name, or
  // non-positive times or rate. The server must outlive the device.
  IgtlDevice(Server& server, IgtlDeviceConfig config);
  ~IgtlDevice() override;

  void open() override;   // attaches to the server (poses received before open() are ignored)
  void close() override;  // sends zero force and detaches
  void read(haptic::DeviceState& state) override;
  void write_force(const Eigen::Vector3d& force) override;
  const haptic::DeviceLimits& limits() const override { return config_.limits; }
  std::string name() const override { return "igtl:" + config_.name; }

  // Servo side, valid after read(): s since the newest pose was received (infinite before one).
  double stream_age() const { return age_; }
  bool stale() const { return !(age_ <= config_.timeout); }
  std::uint64_t poses_received() const { return poses_.load(std::memory_order_relaxed); }

 private:
  struct Pose {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
    double steady = -1;  // s, receipt time
  };
  const std::string& device_name() const override { return config_.name; }
  std::uint32_t peer_address() const override { return peer_; }
  double force_rate() const override { return config_.force_rate; }
  void on_pose(const float (&matrix)[4][4], double steady_s) override;
  Eigen::Vector3d force_to_send() override;

  Server& server_;
  IgtlDeviceConfig config_;
  std::uint32_t peer_ = 0;
  haptic::LatestValue<Pose> pose_;              // network thread -> servo
  haptic::LatestValue<Eigen::Vector3d> force_;  // servo -> network thread
  std::atomic<std::uint64_t> poses_{0};
  haptic::DeviceState last_;  // servo side
  double opened_ = 0;         // steady clock at open(), s
  double age_ = 0;            // servo side
  double gain_ = 0;           // servo side, stale ramp
  double last_write_ = -1;    // servo side, steady s
  bool open_ = false;
};

}  // namespace beatsim::igtl
