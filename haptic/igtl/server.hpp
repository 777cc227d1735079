// haptic/igtl/server.hpp
// An OpenIGTLink (protocol version 1/2 header, openigtlink.org) server that lets navigation
// software (3D Slicer's OpenIGTLinkIF, PLUS, robot bridges) watch a session: the tool pose as
// TRANSFORM "Tool", the located contact as POINT "Contact", the deformed tissue surface as
// POLYDATA "Surface", the rectified left camera frame as IMAGE "LeftCamera" and the force, modes
// and rates as STRING "Status" (format_status below). It also takes TRANSFORM streams from a
// tracker or remote master for an IgtlDevice (haptic/igtl/igtl_device.hpp).
//
// Threads: every publish_*() copies into a latest-value slot and returns; it never waits on the
// network, a lock or a client (one producer thread per publish_* function). One network thread
// owned by the server packs the newest values at their rates and sends them with non-blocking
// sockets; a client whose queue is full loses messages (counted in ClientStats::dropped), a
// vanished client is closed. Bounds: at most max_clients connections (others are refused and
// counted), incoming bodies larger than max_body_bytes or a header that is not OpenIGTLink close
// that client (counted), and each client is read at most max_read_rate messages per second.
//
// A client that sends GET_POLYDATA, GET_IMAGE, GET_TRANSFORM or GET_STRING becomes a query client:
// it is no longer streamed to and each query is answered with the newest value of that type
// (as OpenIGTLink's PolyDataClient expects).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace beatsim::igtl {

struct ServerConfig {
  std::string bind = "127.0.0.1";         // listening address; "0.0.0.0" for every interface
  int port = 18944;                       // TCP port (OpenIGTLink's default); 0 picks a free one
  int max_clients = 8;                    // connections beyond this are accepted and closed at once
  std::size_t max_body_bytes = 1 << 16;   // largest incoming message body accepted, bytes
  double max_read_rate = 2000;            // incoming messages per second per client (token bucket)
  std::size_t max_queue_bytes = 4 << 20;  // bytes waiting to be sent per client before drops
  double pose_rate = 100;                 // Hz, TRANSFORM "Tool" and POINT "Contact"
  double surface_rate = 10;               // Hz, POLYDATA "Surface"
  double image_rate = 10;                 // Hz, IMAGE "LeftCamera"
  double status_rate = 10;                // Hz, STRING "Status"
  double poll_period = 0.5e-3;            // s, the network thread's wake-up period
};

// The STRING "Status" payload: key=value pairs separated by ';', units in the keys, in this order:
// t_s, force_x_N, force_y_N, force_z_N, force_N, contact (0/1), depth_mm, collision, force_source,
// watchdog (0/1), servo_Hz, vision_Hz, fem_Hz, model_age_s. Example:
// t_s=1.250000;force_x_N=0.000000;force_y_N=0.000000;force_z_N=0.412000;force_N=0.412000;contact=1;
// depth_mm=0.830000;collision=robust;force_source=fem;watchdog=0;servo_Hz=1000.0;vision_Hz=30.0;
// fem_Hz=30.0;model_age_s=0.021000
struct Status {
  double time = 0;                                  // s, session clock
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, rendered on the stylus, world frame
  bool contact = false;
  double depth_mm = 0;                  // mm, penetration below the surface
  std::array<char, 16> collision{};     // mode name, NUL-terminated
  std::array<char, 16> force_source{};  // mode name, NUL-terminated
  bool watchdog = false;
  double servo_hz = 0, vision_hz = 0, fem_hz = 0;  // measured rates, Hz
  double model_age_s = 0;                          // s, age of the model in force
  void set_modes(const char* collision_name, const char* force_source_name);
};
std::string format_status(const Status& s);

struct ClientStats {
  std::string peer;            // "address:port"
  std::uint64_t sent = 0;      // messages handed to the socket
  std::uint64_t dropped = 0;   // messages dropped because the client's queue was full
  std::uint64_t received = 0;  // messages read from the client
  bool query = false;          // answers queries instead of streaming
};

struct ServerStats {
  std::uint64_t accepted = 0;              // connections served
  std::uint64_t refused = 0;               // connections closed at once (max_clients reached)
  std::uint64_t closed_bad_header = 0;     // clients closed for a header that is not OpenIGTLink
  std::uint64_t closed_oversized = 0;      // clients closed for a body above max_body_bytes
  std::uint64_t closed_bad_body = 0;       // clients closed for a CRC or size error in a body
  std::uint64_t throttled = 0;             // times a client's reading paused at max_read_rate
  std::uint64_t dropped = 0;               // messages dropped over all clients (full queues)
  std::uint64_t device_rejected_name = 0;  // TRANSFORMs for the device with another device name
  std::uint64_t device_rejected_peer = 0;  // TRANSFORMs with the device's name from another address
  std::uint64_t device_accepted = 0;       // TRANSFORMs handed to the device
  std::vector<ClientStats> clients;        // the clients connected now
};

class DeviceLink;  // haptic/igtl/igtl_device.hpp

class Server {
 public:
  // Binds and listens at once; throws std::runtime_error naming the address, the port and the
  // reason when it cannot (e.g. "igtl: cannot listen on 127.0.0.1:18944: Address already in use").
  explicit Server(ServerConfig config = {});
  ~Server();  // stops the network thread and closes every client
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;  // the port listened on (the chosen one when config.port was 0)
  const ServerConfig& config() const;

  // Session side: wait-free copies into the newest-value slots. Times are the session clock (s);
  // each message's header time stamp is the wall clock at the publish call.
  void publish_tool(const Eigen::Vector3d& position_mm, const Eigen::Quaterniond& orientation, double t);
  void publish_contact(const Eigen::Vector3d& point_mm, bool contact, double t);
  void publish_status(const Status& status);
  // vertices: #V by 3 (mm, world frame); triangles: #F by 3 vertex ids (haptic::Surface's
  // positions and triangles). Calls faster than surface_rate return at once (only what will be
  // sent is copied).
  void publish_surface(const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<Eigen::Vector3i>& triangles, double t);
  // 8-bit image, channels 1 (grey) or 3 (interleaved; bgr: OpenCV's order, swapped to the RGB
  // that IMAGE carries); stride: bytes per row (cv::Mat::step). Pixel spacing is written as 1
  // (pixels). Calls faster than image_rate return at once.
  void publish_image(const std::uint8_t* data, int width, int height, int channels, std::size_t stride,
                     double t, bool bgr = false);

  // A snapshot of the counters (locks the statistics briefly; not for the servo thread).
  ServerStats stats() const;

  // For IgtlDevice: at most one device link at a time; the link must outlive the attachment.
  void attach(DeviceLink* link);
  void detach(DeviceLink* link);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace beatsim::igtl
