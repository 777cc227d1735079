#include "haptic/igtl/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <igtlImageMessage.h>
#include <igtlPointMessage.h>
#include <igtlPolyDataMessage.h>
#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>
#include <igtl_util.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "haptic/igtl/igtl_device.hpp"
#include "haptic/latest_value.hpp"

namespace beatsim::igtl {

namespace {

using Bytes = std::vector<std::uint8_t>;
using Packed = std::shared_ptr<const Bytes>;

double steady_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::uint64_t be64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

// A fixed-size header field is text when it is printable ASCII up to its first NUL.
bool text_field(const std::uint8_t* p, std::size_t n, bool nonempty) {
  std::size_t i = 0;
  for (; i < n && p[i] != 0; ++i)
    if (p[i] < 0x20 || p[i] > 0x7e) return false;
  return !nonempty || i > 0;
}

std::string field(const std::uint8_t* p, std::size_t n) {
  std::size_t len = 0;
  while (len < n && p[len] != 0) ++len;
  return std::string(reinterpret_cast<const char*>(p), len);
}

std::uint32_t parse_ipv4(const std::string& address, const char* what) {
  const std::string a = address == "localhost" ? "127.0.0.1" : address;
  in_addr out{};
  if (inet_pton(AF_INET, a.c_str(), &out) != 1)
    throw std::invalid_argument(std::string("igtl: ") + what + " '" + address + "' is not an IPv4 address");
  return out.s_addr;
}

void stamp(::igtl::MessageBase* m, double wall) {
  ::igtl::TimeStamp::Pointer ts = ::igtl::TimeStamp::New();
  ts->SetTime(wall);
  m->SetTimeStamp(ts);
}

Packed bytes_of(::igtl::MessageBase* m) {
  m->Pack();
  const auto* p = static_cast<const std::uint8_t*>(m->GetPackPointer());
  return std::make_shared<const Bytes>(p, p + m->GetPackSize());
}

// Row-major 4x4 into OpenIGTLink's matrix (rotation columns, translation in the last column).
Packed pack_transform(const char* device, const Eigen::Matrix3d& r, const Eigen::Vector3d& p, double wall) {
  ::igtl::TransformMessage::Pointer m = ::igtl::TransformMessage::New();
  m->SetDeviceName(device);
  ::igtl::Matrix4x4 mat;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      mat[i][j] = i == 3 ? (j == 3 ? 1.0f : 0.0f) : static_cast<float>(j == 3 ? p[i] : r(i, j));
  m->SetMatrix(mat);
  stamp(m.GetPointer(), wall);
  return bytes_of(m.GetPointer());
}

Packed pack_string(const char* device, const std::string& text, double wall) {
  ::igtl::StringMessage::Pointer m = ::igtl::StringMessage::New();
  m->SetDeviceName(device);
  m->SetEncoding(3);  // IANA MIBenum 3: US-ASCII
  m->SetString(text.c_str());
  stamp(m.GetPointer(), wall);
  return bytes_of(m.GetPointer());
}

struct PoseValue {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double time = 0, wall = 0;
};
struct ContactValue {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool contact = false;
  double time = 0, wall = 0;
};
struct StatusValue {
  Status status;
  double wall = 0;
};
struct SurfaceValue {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  double time = 0, wall = 0;
};
struct ImageValue {
  Bytes pixels;
  int width = 0, height = 0, channels = 1;
  double time = 0, wall = 0;
};

Packed pack_contact(const ContactValue& c) {
  ::igtl::PointMessage::Pointer m = ::igtl::PointMessage::New();
  m->SetDeviceName("Contact");
  ::igtl::PointElement::Pointer e = ::igtl::PointElement::New();
  e->SetName("Contact");
  e->SetGroupName("Contact");
  e->SetRGBA(255, 64, 32, 255);
  e->SetPosition(static_cast<float>(c.point.x()), static_cast<float>(c.point.y()),
                 static_cast<float>(c.point.z()));
  e->SetRadius(1.0f);
  e->SetOwner("Tool");
  m->AddPointElement(e);
  stamp(m.GetPointer(), c.wall);
  return bytes_of(m.GetPointer());
}

Packed pack_surface(const SurfaceValue& s) {
  ::igtl::PolyDataMessage::Pointer m = ::igtl::PolyDataMessage::New();
  m->SetDeviceName("Surface");
  ::igtl::PolyDataPointArray::Pointer points = ::igtl::PolyDataPointArray::New();
  for (const Eigen::Vector3d& v : s.vertices)
    points->AddPoint(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  ::igtl::PolyDataCellArray::Pointer polys = ::igtl::PolyDataCellArray::New();
  for (const auto& f : s.triangles) {
    igtlUint32 cell[3] = {static_cast<igtlUint32>(f[0]), static_cast<igtlUint32>(f[1]),
                          static_cast<igtlUint32>(f[2])};
    polys->AddCell(3, cell);
  }
  m->SetPoints(points);
  m->SetPolygons(polys);
  stamp(m.GetPointer(), s.wall);
  return bytes_of(m.GetPointer());
}

Packed pack_image(const ImageValue& im) {
  ::igtl::ImageMessage::Pointer m = ::igtl::ImageMessage::New();
  m->SetDeviceName("LeftCamera");
  m->SetDimensions(im.width, im.height, 1);
  m->SetSpacing(1.0f, 1.0f, 1.0f);
  m->SetScalarTypeToUint8();
  m->SetNumComponents(im.channels);
  m->AllocateScalars();
  std::memcpy(m->GetScalarPointer(), im.pixels.data(), im.pixels.size());
  stamp(m.GetPointer(), im.wall);
  return bytes_of(m.GetPointer());
}

// A rate gate for the network thread: due() at most `rate` times per second.
struct Pacer {
  double period = 0, next = 0;
  explicit Pacer(double rate) : period(rate > 0 ? 1 / rate : 0) {}
  bool due(double now) {
    if (period <= 0 || now < next) return false;
    next = std::max(next + period, now);
    return true;
  }
};

struct Client {
  int fd = -1;
  std::uint32_t address = 0;
  ClientStats stats;
  std::deque<Packed> queue;
  std::size_t queued_bytes = 0, front_offset = 0;
  std::uint8_t header[IGTL_HEADER_SIZE]{};
  std::size_t header_have = 0;
  Bytes body;
  std::size_t body_have = 0;
  bool in_body = false;
  double tokens = 0, refilled = 0;
  bool throttled = false;
  bool closing = false;
};

}  // namespace

void Status::set_modes(const char* collision_name, const char* force_source_name) {
  std::snprintf(collision.data(), collision.size(), "%s", collision_name ? collision_name : "");
  std::snprintf(force_source.data(), force_source.size(), "%s", force_source_name ? force_source_name : "");
}

std::string format_status(const Status& s) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "t_s=%.6f;force_x_N=%.6f;force_y_N=%.6f;force_z_N=%.6f;force_N=%.6f;contact=%d;depth_mm=%.6f;"
      "collision=%s;force_source=%s;watchdog=%d;servo_Hz=%.1f;vision_Hz=%.1f;fem_Hz=%.1f;model_age_s=%.6f",
      s.time, s.force.x(), s.force.y(), s.force.z(), s.force.norm(), s.contact ? 1 : 0, s.depth_mm,
      s.collision.data(), s.force_source.data(), s.watchdog ? 1 : 0, s.servo_hz, s.vision_hz, s.fem_hz,
      s.model_age_s);
  return buf;
}

struct Server::Impl {
  ServerConfig config;
  int listen_fd = -1;
  int port = 0;
  std::atomic<bool> running{true};
  std::thread thread;

  haptic::LatestValue<PoseValue> pose;
  haptic::LatestValue<ContactValue> contact;
  haptic::LatestValue<StatusValue> status;
  haptic::LatestValue<SurfaceValue> surface;
  haptic::LatestValue<ImageValue> image;
  double surface_next = 0, image_next = 0;  // producer side gates

  // Newest packed message of each type, kept for query clients (network thread only).
  Packed last_pose, last_status, last_surface, last_image;

  mutable std::mutex mutex;  // guards link and stats (never taken by a publisher)
  DeviceLink* link = nullptr;
  int device_client = -1;  // fd of the client whose pose the device took last (network thread)
  DeviceLink* device_client_link = nullptr;  // the device that took it
  ServerStats counters;
  std::vector<Client> clients;        // network thread only
  std::vector<ClientStats> snapshot;  // under mutex: clients' counters, refreshed every 20 ms
  double snapshot_next = 0;

  explicit Impl(ServerConfig c) : config(std::move(c)) {}
  void run();
  void accept_clients();
  void read_client(Client& c, double now);
  bool handle_message(Client& c, double now);
  void enqueue(Client& c, const Packed& m);
  void broadcast(const Packed& m);
  void flush(Client& c);
  void produce(double now, Pacer& pose_pacer, Pacer& status_pacer, Pacer& force_pacer);
  void close_client(Client& c, std::uint64_t ServerStats::*reason);
};

void Server::Impl::close_client(Client& c, std::uint64_t ServerStats::*reason) {
  if (reason) {
    std::lock_guard<std::mutex> lock(mutex);
    ++(counters.*reason);
  }
  c.closing = true;
}

void Server::Impl::enqueue(Client& c, const Packed& m) {
  if (c.closing) return;
  if (!c.queue.empty() && c.queued_bytes + m->size() > config.max_queue_bytes) {
    ++c.stats.dropped;
    std::lock_guard<std::mutex> lock(mutex);
    ++counters.dropped;
    return;
  }
  c.queue.push_back(m);
  c.queued_bytes += m->size();
}

void Server::Impl::broadcast(const Packed& m) {
  for (Client& c : clients)
    if (!c.stats.query) enqueue(c, m);
}

void Server::Impl::flush(Client& c) {
  while (!c.closing && !c.queue.empty()) {
    const Bytes& front = *c.queue.front();
    const ssize_t n = ::send(c.fd, front.data() + c.front_offset, front.size() - c.front_offset,
                             MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      c.closing = true;  // vanished client
      return;
    }
    c.front_offset += static_cast<std::size_t>(n);
    if (c.front_offset == front.size()) {
      c.queued_bytes -= front.size();
      c.queue.pop_front();
      c.front_offset = 0;
      ++c.stats.sent;
    }
  }
}

void Server::Impl::accept_clients() {
  for (;;) {
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    const int fd =
        ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    if (static_cast<int>(clients.size()) >= config.max_clients) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++counters.refused;  // counted before the client can see the close
      }
      ::close(fd);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    Client c;
    c.fd = fd;
    c.address = addr.sin_addr.s_addr;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &addr.sin_addr, text, sizeof text);
    c.stats.peer = std::string(text) + ":" + std::to_string(ntohs(addr.sin_port));
    c.tokens = std::max(1.0, config.max_read_rate / 10);
    c.refilled = steady_now();
    clients.push_back(std::move(c));
    std::lock_guard<std::mutex> lock(mutex);
    ++counters.accepted;
  }
}

// Reads at most one message per token; a header or body arrives over as many reads as it takes.
void Server::Impl::read_client(Client& c, double now) {
  const double burst = std::max(1.0, config.max_read_rate / 10);
  c.tokens = std::min(burst, c.tokens + (now - c.refilled) * config.max_read_rate);
  c.refilled = now;
  while (!c.closing && c.tokens >= 1) {
    std::uint8_t* dst = c.in_body ? c.body.data() + c.body_have : c.header + c.header_have;
    const std::size_t want = c.in_body ? c.body.size() - c.body_have : IGTL_HEADER_SIZE - c.header_have;
    const ssize_t n = want == 0 ? 0 : ::recv(c.fd, dst, want, MSG_DONTWAIT);
    if (want != 0 && n == 0) {
      c.closing = true;  // orderly shutdown by the client
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.closing = true;
      return;
    }
    if (!c.in_body) {
      c.header_have += static_cast<std::size_t>(n);
      if (c.header_have < IGTL_HEADER_SIZE) continue;
      const std::uint16_t version = be16(c.header);
      if (version < 1 || version > 3 || !text_field(c.header + 2, IGTL_HEADER_TYPE_SIZE, true) ||
          !text_field(c.header + 14, IGTL_HEADER_NAME_SIZE, false)) {
        close_client(c, &ServerStats::closed_bad_header);
        return;
      }
      const std::uint64_t size = be64(c.header + 42);
      if (size > config.max_body_bytes) {
        close_client(c, &ServerStats::closed_oversized);
        return;
      }
      c.body.resize(static_cast<std::size_t>(size));
      c.body_have = 0;
      c.in_body = true;
      if (size > 0) continue;
    } else {
      c.body_have += static_cast<std::size_t>(n);
      if (c.body_have < c.body.size()) continue;
    }
    c.in_body = false;
    c.header_have = 0;
    c.tokens -= 1;
    ++c.stats.received;
    if (!handle_message(c, now)) return;
  }
  if (c.tokens < 1 && !c.throttled) {
    c.throttled = true;
    std::lock_guard<std::mutex> lock(mutex);
    ++counters.throttled;
  }
}

bool Server::Impl::handle_message(Client& c, double now) {
  const std::string type = field(c.header + 2, IGTL_HEADER_TYPE_SIZE);
  const std::string device = field(c.header + 14, IGTL_HEADER_NAME_SIZE);
  const std::uint16_t version = be16(c.header);
  if (type.rfind("GET_", 0) == 0) {
    c.stats.query = true;
    const Packed* reply = type == "GET_POLYDATA"    ? &last_surface
                          : type == "GET_IMAGE"     ? &last_image
                          : type == "GET_TRANSFORM" ? &last_pose
                          : type == "GET_STRING"    ? &last_status
                                                    : nullptr;
    if (reply && *reply) enqueue(c, *reply);
    return true;
  }
  if (type != "TRANSFORM" || version > 2) return true;  // not for us: read and ignored
  // TRANSFORM body (v1/v2): 12 big-endian float32, rotation columns then translation; CRC-64.
  if (c.body.size() != 48 || be64(c.header + 50) != ::crc64(c.body.data(), c.body.size(), 0ULL)) {
    close_client(c, &ServerStats::closed_bad_body);
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (!link) return true;
  if (device != link->device_name()) {
    ++counters.device_rejected_name;
    return true;
  }
  if (c.address != link->peer_address()) {
    ++counters.device_rejected_peer;
    return true;
  }
  float v[12];
  for (int i = 0; i < 12; ++i) {
    const std::uint32_t bits = be32(c.body.data() + 4 * i);
    std::memcpy(&v[i], &bits, sizeof bits);
  }
  const float m[4][4] = {
      {v[0], v[3], v[6], v[9]}, {v[1], v[4], v[7], v[10]}, {v[2], v[5], v[8], v[11]}, {0, 0, 0, 1}};
  link->on_pose(m, now);
  ++counters.device_accepted;
  device_client = c.fd;
  device_client_link = link;
  return true;
}

void Server::Impl::produce(double now, Pacer& pose_pacer, Pacer& status_pacer, Pacer& force_pacer) {
  if (pose_pacer.due(now)) {
    if (pose.take()) {
      const PoseValue& p = pose.current();
      last_pose = pack_transform("Tool", p.orientation.toRotationMatrix(), p.position, p.wall);
      broadcast(last_pose);
    }
    if (contact.take() && contact.current().contact) broadcast(pack_contact(contact.current()));
  }
  if (status_pacer.due(now) && status.take()) {
    last_status = pack_string("Status", format_status(status.current().status), status.current().wall);
    broadcast(last_status);
  }
  if (surface.take()) {
    last_surface = pack_surface(surface.current());
    broadcast(last_surface);
  }
  if (image.take()) {
    last_image = pack_image(image.current());
    broadcast(last_image);
  }
  Eigen::Vector3d f;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!link || device_client < 0 || device_client_link != link) return;
    if (force_pacer.period != 1 / link->force_rate()) force_pacer = Pacer(link->force_rate());
    if (!force_pacer.due(now)) return;
    f = link->force_to_send();
  }
  auto it =
      std::find_if(clients.begin(), clients.end(), [&](const Client& c) { return c.fd == device_client; });
  if (it == clients.end()) return;
  char text[160];
  std::snprintf(text, sizeof text, "force_x_N=%.6f;force_y_N=%.6f;force_z_N=%.6f", f.x(), f.y(), f.z());
  const double wall = wall_now();
  enqueue(*it, pack_string("Force", text, wall));
  enqueue(*it, pack_transform("Force", Eigen::Matrix3d::Identity(), f, wall));
}

void Server::Impl::run() {
  Pacer pose_pacer(config.pose_rate), status_pacer(config.status_rate), force_pacer(0);
  std::vector<pollfd> fds;
  const auto nanos = static_cast<long>(config.poll_period * 1e9);
  const timespec wait{nanos / 1000000000L, nanos % 1000000000L};
  while (running.load(std::memory_order_relaxed)) {
    const double now = steady_now();
    fds.assign(1, pollfd{listen_fd, POLLIN, 0});
    for (Client& c : clients) {
      const double burst = std::max(1.0, config.max_read_rate / 10);
      const bool can_read = std::min(burst, c.tokens + (now - c.refilled) * config.max_read_rate) >= 1;
      if (can_read) c.throttled = false;
      short events = can_read ? POLLIN : 0;
      if (!c.queue.empty()) events = static_cast<short>(events | POLLOUT);
      fds.push_back(pollfd{c.fd, events, 0});
    }
    ::ppoll(fds.data(), fds.size(), &wait, nullptr);
    const double t = steady_now();
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = clients[i];
      const short rev = fds[i + 1].revents;
      if (rev & (POLLERR | POLLNVAL)) c.closing = true;
      if (rev & (POLLIN | POLLHUP)) read_client(c, t);
    }
    produce(t, pose_pacer, status_pacer, force_pacer);
    for (Client& c : clients) flush(c);
    for (Client& c : clients)
      if (c.closing) {
        ::close(c.fd);
        if (c.fd == device_client) device_client = -1;
      }
    clients.erase(std::remove_if(clients.begin(), clients.end(), [](const Client& c) { return c.closing; }),
                  clients.end());
    if (fds[0].revents & POLLIN) accept_clients();
    if (t >= snapshot_next) {  // the per-client counters, for stats(), 50 times a second
      snapshot_next = t + 0.02;
      std::lock_guard<std::mutex> lock(mutex);
      snapshot.clear();
      for (const Client& c : clients) snapshot.push_back(c.stats);
    }
  }
  for (Client& c : clients) ::close(c.fd);
  clients.clear();
}

Server::Server(ServerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
  const ServerConfig& c = impl_->config;
  if (c.port < 0 || c.port > 65535)
    throw std::invalid_argument("igtl: port " + std::to_string(c.port) + " is out of range");
  if (c.max_clients < 1 || !(c.max_read_rate > 0) || c.max_body_bytes == 0 || !(c.poll_period > 0))
    throw std::invalid_argument(
        "igtl: max_clients, max_read_rate, max_body_bytes and poll_period must be positive");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(c.port));
  addr.sin_addr.s_addr = parse_ipv4(c.bind, "bind address");
  const std::string where = c.bind + ":" + std::to_string(c.port);
  impl_->listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (impl_->listen_fd < 0)
    throw std::runtime_error("igtl: cannot create a socket: " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(impl_->listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(impl_->listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(impl_->listen_fd, 16) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(impl_->listen_fd);
    throw std::runtime_error("igtl: cannot listen on " + where + ": " + reason);
  }
  socklen_t len = sizeof addr;
  ::getsockname(impl_->listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
  impl_->port = ntohs(addr.sin_port);
  impl_->thread = std::thread([this] { impl_->run(); });
}

Server::~Server() {
  impl_->running.store(false);
  impl_->thread.join();
  ::close(impl_->listen_fd);
}

int Server::port() const { return impl_->port; }
const ServerConfig& Server::config() const { return impl_->config; }

void Server::publish_tool(const Eigen::Vector3d& position_mm, const Eigen::Quaterniond& orientation,
                          double t) {
  PoseValue& v = impl_->pose.back();
  v.position = position_mm;
  v.orientation = orientation;
  v.time = t;
  v.wall = wall_now();
  impl_->pose.publish();
}

void Server::publish_contact(const Eigen::Vector3d& point_mm, bool in_contact, double t) {
  ContactValue& v = impl_->contact.back();
  v.point = point_mm;
  v.contact = in_contact;
  v.time = t;
  v.wall = wall_now();
  impl_->contact.publish();
}

void Server::publish_status(const Status& s) {
  StatusValue& v = impl_->status.back();
  v.status = s;
  v.wall = wall_now();
  impl_->status.publish();
}

void Server::publish_surface(const std::vector<Eigen::Vector3d>& vertices,
                             const std::vector<Eigen::Vector3i>& triangles, double t) {
  const double now = steady_now();
  if (impl_->config.surface_rate <= 0 || now < impl_->surface_next) return;
  impl_->surface_next = now + 1 / impl_->config.surface_rate;
  SurfaceValue& v = impl_->surface.back();
  v.vertices.assign(vertices.begin(), vertices.end());
  v.triangles.assign(triangles.begin(), triangles.end());
  v.time = t;
  v.wall = wall_now();
  impl_->surface.publish();
}

void Server::publish_image(const std::uint8_t* data, int width, int height, int channels, std::size_t stride,
                           double t, bool bgr) {
  if (!(channels == 1 || channels == 3) || width <= 0 || height <= 0 || !data)
    throw std::invalid_argument("igtl: publish_image takes a non-empty 8-bit image with 1 or 3 channels");
  const double now = steady_now();
  if (impl_->config.image_rate <= 0 || now < impl_->image_next) return;
  impl_->image_next = now + 1 / impl_->config.image_rate;
  ImageValue& v = impl_->image.back();
  const auto row = static_cast<std::size_t>(width * channels);
  v.pixels.resize(row * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    std::memcpy(v.pixels.data() + row * static_cast<std::size_t>(y),
                data + stride * static_cast<std::size_t>(y), row);
  if (bgr && channels == 3)
    for (std::size_t i = 0; i + 2 < v.pixels.size(); i += 3) std::swap(v.pixels[i], v.pixels[i + 2]);
  v.width = width;
  v.height = height;
  v.channels = channels;
  v.time = t;
  v.wall = wall_now();
  impl_->image.publish();
}

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ServerStats s = impl_->counters;
  s.clients = impl_->snapshot;
  return s;
}

void Server::attach(DeviceLink* link) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->link && impl_->link != link)
    throw std::logic_error("igtl: the server already has a device attached");
  impl_->link = link;
}

void Server::detach(DeviceLink* link) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->link == link) impl_->link = nullptr;
}

}  // namespace beatsim::igtl
