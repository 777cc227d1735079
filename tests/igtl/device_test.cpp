// IgtlDevice: the master pose comes from TRANSFORMs of one name and one address only; the force
// goes back as STRING and TRANSFORM "Force"; a silent stream is reported stale and ramps the
// force to zero.
#include <gtest/gtest.h>

#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>

#include <thread>

#include "haptic/igtl/igtl_device.hpp"
#include "haptic/igtl/server.hpp"
#include "tests/igtl/test_client.hpp"

namespace beatsim::igtl {
namespace {

using test::TestClient;

ServerConfig any_port() {
  ServerConfig c;
  c.port = 0;
  return c;
}

// Reads the device until its position is `want` (poses arrive on the server's thread).
bool reaches(IgtlDevice& d, const Eigen::Vector3d& want, double timeout_s = 3.0) {
  const double end = test::wall_seconds() + timeout_s;
  haptic::DeviceState s;
  while (test::wall_seconds() < end) {
    d.read(s);
    if ((s.position - want).norm() < 1e-4) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

TEST(IgtlDevice, TakesTheNamedStreamAsTheMasterPose) {
  Server server(any_port());
  IgtlDeviceConfig dc;
  dc.name = "Master";
  IgtlDevice device(server, dc);
  device.open();
  TestClient client(server.port());
  // A rotation of 90 degrees about z, scaled by 0.9 (a slightly non-orthonormal tracker matrix).
  const float m[4][4] = {{0, -0.9f, 0, 10}, {0.9f, 0, 0, -20}, {0, 0, 0.9f, 30}, {0, 0, 0, 1}};
  auto msg = TestClient::transform("Master", m);
  client.send_raw(msg.data(), msg.size());
  ASSERT_TRUE(reaches(device, Eigen::Vector3d(10, -20, 30)));
  haptic::DeviceState s;
  device.read(s);
  const Eigen::Quaterniond want(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(s.orientation.angularDistance(want), 0, 1e-6);
  EXPECT_FALSE(device.stale());
  EXPECT_GE(s.time, 0);
  EXPECT_EQ(device.name(), "igtl:Master");
}

TEST(IgtlDevice, WrongDeviceNameIsCountedAndIgnored) {
  Server server(any_port());
  IgtlDeviceConfig dc;
  dc.name = "Master";
  IgtlDevice device(server, dc);
  device.open();
  haptic::DeviceState before;
  device.read(before);
  TestClient client(server.port());
  auto wrong = TestClient::translation("Tracker", 5, 5, 5);
  client.send_raw(wrong.data(), wrong.size());
  const double end = test::wall_seconds() + 3;
  while (server.stats().device_rejected_name == 0 && test::wall_seconds() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(server.stats().device_rejected_name, 1u);
  EXPECT_EQ(device.poses_received(), 0u);
  haptic::DeviceState after;
  device.read(after);
  EXPECT_EQ(after.position, before.position);
  EXPECT_TRUE(device.stale()) << "no accepted pose yet";
  // The connection stays open: the right name on the same socket is taken.
  auto right = TestClient::translation("Master", 5, 5, 5);
  client.send_raw(right.data(), right.size());
  EXPECT_TRUE(reaches(device, Eigen::Vector3d(5, 5, 5)));
}

TEST(IgtlDevice, OtherPeerAddressIsCountedAndIgnored) {
  ServerConfig c = any_port();
  c.bind = "0.0.0.0";  // so that 127.0.0.2 reaches it as well
  Server server(c);
  IgtlDeviceConfig dc;
  dc.name = "Master";
  dc.peer = "127.0.0.1";
  IgtlDevice device(server, dc);
  device.open();
  TestClient other(server.port(), "127.0.0.1", "127.0.0.2");
  auto msg = TestClient::translation("Master", 7, 7, 7);
  other.send_raw(msg.data(), msg.size());
  const double end = test::wall_seconds() + 3;
  while (server.stats().device_rejected_peer == 0 && test::wall_seconds() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(server.stats().device_rejected_peer, 1u);
  EXPECT_EQ(device.poses_received(), 0u);
  EXPECT_THROW(IgtlDevice(server, IgtlDeviceConfig{"Master", "robot.local"}), std::invalid_argument);
}

TEST(IgtlDevice, SendsTheForceBackAsStringAndTransform) {
  Server server(any_port());
  IgtlDeviceConfig dc;
  dc.name = "Master";
  dc.ramp_time = 0;  // no ramp-in: the first force is sent as is
  IgtlDevice device(server, dc);
  device.open();
  TestClient client(server.port());
  auto msg = TestClient::translation("Master", 1, 1, 1);
  client.send_raw(msg.data(), msg.size());
  ASSERT_TRUE(reaches(device, Eigen::Vector3d(1, 1, 1)));
  device.write_force(Eigen::Vector3d(0.25, -1.5, 2));
  // Forces go out at force_rate: skip the zero ones sent before write_force().
  const std::string want = "force_x_N=0.250000;force_y_N=-1.500000;force_z_N=2.000000";
  bool string_seen = false;
  for (int i = 0; i < 50 && !string_seen; ++i) {
    auto s = client.receive_type("STRING");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->device, "Force");
    string_seen = std::string(TestClient::unpack<::igtl::StringMessage>(*s)->GetString()) == want;
  }
  EXPECT_TRUE(string_seen) << want;
  auto t = client.receive_type("TRANSFORM");  // sent right after that STRING
  ASSERT_TRUE(t);
  EXPECT_EQ(t->device, "Force");
  ::igtl::Matrix4x4 m;
  TestClient::unpack<::igtl::TransformMessage>(*t)->GetMatrix(m);
  EXPECT_FLOAT_EQ(m[0][3], 0.25f);
  EXPECT_FLOAT_EQ(m[1][3], -1.5f);
  EXPECT_FLOAT_EQ(m[2][3], 2.0f);
  EXPECT_FLOAT_EQ(m[0][0], 1.0f);
}

TEST(IgtlDevice, SilentStreamIsStaleAndRampsTheForceToZero) {
  Server server(any_port());
  IgtlDeviceConfig dc;
  dc.name = "Master";
  dc.timeout = 0.05;
  dc.ramp_time = 0;
  IgtlDevice device(server, dc);
  device.open();
  TestClient client(server.port());
  auto msg = TestClient::translation("Master", 2, 2, 2);
  client.send_raw(msg.data(), msg.size());
  ASSERT_TRUE(reaches(device, Eigen::Vector3d(2, 2, 2)));
  haptic::DeviceState first;
  device.read(first);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  haptic::DeviceState later;
  device.read(later);
  EXPECT_TRUE(device.stale());
  EXPECT_GT(device.stream_age(), dc.timeout);
  EXPECT_EQ(later.time, first.time) << "the device clock of the reading stops with the stream";
  device.write_force(Eigen::Vector3d(0, 0, 3));
  auto s = client.receive_type("STRING");
  ASSERT_TRUE(s);
  EXPECT_EQ(std::string(TestClient::unpack<::igtl::StringMessage>(*s)->GetString()),
            "force_x_N=0.000000;force_y_N=0.000000;force_z_N=0.000000");
}

}  // namespace
}  // namespace beatsim::igtl
