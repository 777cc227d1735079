// tests/igtl/test_client.hpp
// A minimal OpenIGTLink client for the tests: raw POSIX sockets (so it can also send garbage),
// OpenIGTLink's own message classes to pack and unpack.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <igtlMessageHeader.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beatsim::test {

inline double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct Received {
  std::string type, device;
  double timestamp = 0;  // s, header time stamp (wall clock of the sender)
  double received = 0;   // s, wall clock at the end of the read
  std::vector<std::uint8_t> header, body;
};

class TestClient {
 public:
  explicit TestClient(int port, const char* address = "127.0.0.1") {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, address, &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("test client: cannot connect");
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  // Connects from a given local address (e.g. 127.0.0.2: still the loopback, another peer).
  TestClient(int port, const char* address, const char* from) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in b{};
    b.sin_family = AF_INET;
    inet_pton(AF_INET, from, &b.sin_addr);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&b), sizeof b) != 0)
      throw std::runtime_error("test client: bind");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, address, &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("test client: cannot connect");
  }
  ~TestClient() { ::close(fd_); }
  TestClient(const TestClient&) = delete;
  TestClient& operator=(const TestClient&) = delete;

  bool send_raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    while (n > 0) {
      const ssize_t k = ::send(fd_, p, n, MSG_NOSIGNAL);
      if (k <= 0) return false;
      p += k;
      n -= static_cast<std::size_t>(k);
    }
    return true;
  }
  // Non-blocking: false when the socket buffer is full (a flooding client keeps trying).
  bool try_send_raw(const std::vector<std::uint8_t>& m) {
    return ::send(fd_, m.data(), m.size(), MSG_NOSIGNAL | MSG_DONTWAIT) == static_cast<ssize_t>(m.size());
  }

  static std::vector<std::uint8_t> transform(const char* device, const float (&m)[4][4]) {
    ::igtl::TransformMessage::Pointer t = ::igtl::TransformMessage::New();
    t->SetDeviceName(device);
    ::igtl::Matrix4x4 mat;
    std::memcpy(mat, m, sizeof mat);
    t->SetMatrix(mat);
    t->Pack();
    const auto* p = static_cast<const std::uint8_t*>(t->GetPackPointer());
    return {p, p + t->GetPackSize()};
  }
  static std::vector<std::uint8_t> translation(const char* device, double x, double y, double z) {
    const float m[4][4] = {{1, 0, 0, static_cast<float>(x)},
                           {0, 1, 0, static_cast<float>(y)},
                           {0, 0, 1, static_cast<float>(z)},
                           {0, 0, 0, 1}};
    return transform(device, m);
  }

  // The next message, or nothing when none arrives within timeout_s or the server closed.
  std::optional<Received> receive(double timeout_s = 2.0) {
    Received r;
    r.header.resize(IGTL_HEADER_SIZE);
    if (!read_exact(r.header.data(), r.header.size(), timeout_s)) return std::nullopt;
    ::igtl::MessageHeader::Pointer h = ::igtl::MessageHeader::New();
    h->InitPack();
    std::memcpy(h->GetPackPointer(), r.header.data(), r.header.size());
    h->Unpack();
    r.type = h->GetDeviceType();
    r.device = h->GetDeviceName();
    ::igtl::TimeStamp::Pointer ts = ::igtl::TimeStamp::New();
    h->GetTimeStamp(ts);
    r.timestamp = ts->GetTimeStamp();
    r.body.resize(static_cast<std::size_t>(h->GetBodySizeToRead()));
    if (!read_exact(r.body.data(), r.body.size(), timeout_s)) return std::nullopt;
    r.received = wall_seconds();
    return r;
  }
  // The next message of `type` (others skipped).
  std::optional<Received> receive_type(const std::string& type, double timeout_s = 2.0) {
    const double end = wall_seconds() + timeout_s;
    while (wall_seconds() < end) {
      auto r = receive(end - wall_seconds());
      if (!r) return std::nullopt;
      if (r->type == type) return r;
    }
    return std::nullopt;
  }
  // True when the server closed the connection within timeout_s (anything sent before is read).
  bool closed_by_server(double timeout_s = 2.0) {
    const double end = wall_seconds() + timeout_s;
    std::uint8_t b[4096];
    while (wall_seconds() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n <= 0) return true;
    }
    return false;
  }
  int fd() const { return fd_; }

  // Unpacks a received message into an OpenIGTLink message object (CRC checked).
  template <typename Msg>
  static typename Msg::Pointer unpack(const Received& r) {
    ::igtl::MessageHeader::Pointer h = ::igtl::MessageHeader::New();
    h->InitPack();
    std::memcpy(h->GetPackPointer(), r.header.data(), r.header.size());
    h->Unpack();
    typename Msg::Pointer m = Msg::New();
    m->SetMessageHeader(h);
    m->AllocatePack();
    std::memcpy(m->GetPackBodyPointer(), r.body.data(), r.body.size());
    if (!(m->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY)) throw std::runtime_error("unpack failed (CRC)");
    return m;
  }

 private:
  bool read_exact(std::uint8_t* p, std::size_t n, double timeout_s) {
    const double end = wall_seconds() + timeout_s;
    while (n > 0) {
      const double left = end - wall_seconds();
      if (left <= 0) return false;
      pollfd q{fd_, POLLIN, 0};
      if (::poll(&q, 1, static_cast<int>(left * 1000) + 1) <= 0) continue;
      const ssize_t k = ::recv(fd_, p, n, 0);
      if (k <= 0) return false;
      p += k;
      n -= static_cast<std::size_t>(k);
    }
    return true;
  }
  int fd_ = -1;
};

}  // namespace beatsim::test
