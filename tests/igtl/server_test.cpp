// The OpenIGTLink server against a client of our own: what it streams decodes with OpenIGTLink's
// own classes to what was published; misbehaving clients are closed or throttled and counted
// while the server keeps serving the others.
#include <gtest/gtest.h>
#ifdef __SANITIZE_ADDRESS__
#include <sanitizer/lsan_interface.h>
#endif

#include <igtlImageMessage.h>
#include <igtlPointMessage.h>
#include <igtlPolyDataMessage.h>
#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_util.h>

#include <atomic>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "haptic/igtl/server.hpp"
#include "haptic/igtl/session_feed.hpp"
#include "tests/igtl/test_client.hpp"

namespace beatsim::igtl {
namespace {

using test::TestClient;

ServerConfig any_port() {
  ServerConfig c;
  c.port = 0;
  return c;
}

std::map<std::string, std::string> key_values(const std::string& s) {
  std::map<std::string, std::string> kv;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ';')) {
    const auto eq = item.find('=');
    if (eq != std::string::npos) kv[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return kv;
}

// Waits until pred() holds (the server works on its own thread); false after timeout_s.
template <typename Pred>
bool eventually(Pred pred, double timeout_s = 3.0) {
  const double end = test::wall_seconds() + timeout_s;
  while (test::wall_seconds() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

TEST(IgtlStatus, KeysCarryUnitsAndValuesRoundTrip) {
  Status s;
  s.time = 1.25;
  s.force = Eigen::Vector3d(0.3, -0.4, 1.2);
  s.contact = true;
  s.depth_mm = 0.83;
  s.set_modes("paper", "roark");
  s.servo_hz = 999.5;
  s.model_age_s = 0.021;
  const auto kv = key_values(format_status(s));
  EXPECT_EQ(kv.size(), 14u);
  EXPECT_DOUBLE_EQ(std::stod(kv.at("force_x_N")), 0.3);
  EXPECT_DOUBLE_EQ(std::stod(kv.at("force_z_N")), 1.2);
  EXPECT_NEAR(std::stod(kv.at("force_N")), 1.3, 1e-6);
  EXPECT_EQ(kv.at("collision"), "paper");
  EXPECT_EQ(kv.at("force_source"), "roark");
  EXPECT_EQ(kv.at("contact"), "1");
  EXPECT_DOUBLE_EQ(std::stod(kv.at("servo_Hz")), 999.5);
  EXPECT_DOUBLE_EQ(std::stod(kv.at("model_age_s")), 0.021);
  EXPECT_DOUBLE_EQ(std::stod(kv.at("depth_mm")), 0.83);
}

TEST(IgtlServer, PortInUseIsAClearError) {
  Server first(any_port());
  ServerConfig c;
  c.port = first.port();
  try {
    Server second(c);
    FAIL() << "a second server on the same port must not start";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << what;
    EXPECT_NE(what.find("in use"), std::string::npos) << what;
  }
  ServerConfig bad;
  bad.bind = "not-an-address";
  EXPECT_THROW(Server{bad}, std::invalid_argument);
}

TEST(IgtlServer, StreamsWhatTheSessionPublishes) {
  ServerConfig c = any_port();
  c.surface_rate = 100;
  c.image_rate = 100;
  Server server(c);
  TestClient client(server.port());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));

  const Eigen::Vector3d tool(12.5, -3.25, 40);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.5, Eigen::Vector3d(0, 0, 1)));
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {10, 0, 1}, {0, 10, 2}, {10, 10, 3}};
  const std::vector<Eigen::Vector3i> f = {{0, 1, 2}, {1, 3, 2}};
  std::vector<std::uint8_t> rgb(8 * 6 * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 7);
  Status st;
  st.force = Eigen::Vector3d(0, 0, 0.412);
  st.set_modes("robust", "fem");
  server.publish_tool(tool, q, 0.1);
  server.publish_contact(Eigen::Vector3d(1, 2, 3), true, 0.1);
  server.publish_status(st);
  server.publish_surface(v, f, 0.1);
  server.publish_image(rgb.data(), 8, 6, 3, 8 * 3, 0.1);

  std::map<std::string, test::Received> got;
  while (got.size() < 5) {
    auto r = client.receive();
    ASSERT_TRUE(r) << "only " << got.size() << " message types arrived";
    got[r->type] = *r;
  }
  auto t = TestClient::unpack<::igtl::TransformMessage>(got.at("TRANSFORM"));
  EXPECT_EQ(std::string(t->GetDeviceName()), "Tool");
  ::igtl::Matrix4x4 m;
  t->GetMatrix(m);
  const Eigen::Matrix3d r = q.toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m[i][3], tool[i], 1e-5);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], r(i, j), 1e-6);
  }
  auto p = TestClient::unpack<::igtl::PointMessage>(got.at("POINT"));
  ASSERT_EQ(p->GetNumberOfPointElement(), 1);
  ::igtl::PointElement::Pointer e;
  p->GetPointElement(0, e);
  float pos[3];
  e->GetPosition(pos);
  EXPECT_FLOAT_EQ(pos[0], 1);
  EXPECT_FLOAT_EQ(pos[2], 3);
  auto s = TestClient::unpack<::igtl::StringMessage>(got.at("STRING"));
  EXPECT_EQ(key_values(s->GetString()).at("force_z_N"), "0.412000");
  ::igtl::PolyDataMessage::Pointer pd;
  {
#ifdef __SANITIZE_ADDRESS__
    // OpenIGTLink 1.11's PolyDataMessage::UnpackContent leaks its 80-byte info struct (client side
    // only: packing, which the server does, does not).
    __lsan::ScopedDisabler library_leak;
#endif
    pd = TestClient::unpack<::igtl::PolyDataMessage>(got.at("POLYDATA"));
  }
  ASSERT_EQ(pd->GetPoints()->GetNumberOfPoints(), 4);
  float last[3];
  pd->GetPoints()->GetPoint(3, last);
  EXPECT_FLOAT_EQ(last[2], 3);
  ASSERT_EQ(pd->GetPolygons()->GetNumberOfCells(), 2);
  std::list<igtlUint32> cell;
  pd->GetPolygons()->GetCell(1, cell);
  EXPECT_EQ(std::vector<igtlUint32>(cell.begin(), cell.end()), (std::vector<igtlUint32>{1, 3, 2}));
  auto im = TestClient::unpack<::igtl::ImageMessage>(got.at("IMAGE"));
  int dims[3];
  im->GetDimensions(dims);
  EXPECT_EQ(dims[0], 8);
  EXPECT_EQ(dims[1], 6);
  EXPECT_EQ(im->GetNumComponents(), 3);
  EXPECT_EQ(std::memcmp(im->GetScalarPointer(), rgb.data(), rgb.size()), 0);
  // The header time stamp is the wall clock of the publish call.
  EXPECT_NEAR(got.at("TRANSFORM").timestamp, test::wall_seconds(), 5.0);
}

TEST(IgtlServer, GarbageBytesCloseThatClientOnly) {
  Server server(any_port());
  TestClient good(server.port());
  TestClient bad(server.port());
  std::vector<std::uint8_t> junk(200);
  std::mt19937 rng(7);
  for (auto& b : junk) b = static_cast<std::uint8_t>(rng() % 32);  // control bytes: never a type name
  bad.send_raw(junk.data(), junk.size());
  EXPECT_TRUE(bad.closed_by_server());
  EXPECT_EQ(server.stats().closed_bad_header, 1u);
  server.publish_tool(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity(), 0);
  EXPECT_TRUE(good.receive_type("TRANSFORM")) << "the other client is still served";
}

TEST(IgtlServer, OversizedHeaderClosesThatClient) {
  ServerConfig c = any_port();
  c.max_body_bytes = 1024;
  Server server(c);
  TestClient client(server.port());
  auto m = TestClient::translation("Tracker", 0, 0, 0);
  const std::uint64_t huge = 1ULL << 40;  // body size field: bytes 42..49, big-endian
  for (int i = 0; i < 8; ++i)
    m[42 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(huge >> (56 - 8 * i));
  client.send_raw(m.data(), IGTL_HEADER_SIZE);
  EXPECT_TRUE(client.closed_by_server());
  EXPECT_EQ(server.stats().closed_oversized, 1u);
  EXPECT_EQ(server.stats().closed_bad_header, 0u);
  TestClient next(server.port());  // the server keeps accepting
  EXPECT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));
}

TEST(IgtlServer, CorruptTransformBodyClosesThatClient) {
  Server server(any_port());
  TestClient client(server.port());
  auto m = TestClient::translation("Tracker", 1, 2, 3);
  ASSERT_EQ(m.size(), IGTL_HEADER_SIZE + 48u);
  m.at(IGTL_HEADER_SIZE + 47) ^= 0x5a;  // the CRC in the header no longer matches the body
  client.send_raw(m.data(), m.size());
  EXPECT_TRUE(client.closed_by_server());
  EXPECT_EQ(server.stats().closed_bad_body, 1u);
  // A TRANSFORM of the wrong size (40 bytes, its CRC right) is closed as well.
  TestClient sized(server.port());
  std::vector<std::uint8_t> short_body(m.begin(), m.begin() + IGTL_HEADER_SIZE + 40);
  const std::uint64_t n = 40, crc = ::crc64(short_body.data() + IGTL_HEADER_SIZE, 40, 0ULL);
  for (int i = 0; i < 8; ++i) {
    short_body.at(42 + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(n >> (56 - 8 * i));
    short_body.at(50 + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(crc >> (56 - 8 * i));
  }
  sized.send_raw(short_body.data(), short_body.size());
  EXPECT_TRUE(sized.closed_by_server());
  EXPECT_EQ(server.stats().closed_bad_body, 2u);
}

TEST(IgtlServer, ClientsBeyondTheBoundAreRefused) {
  ServerConfig c = any_port();
  c.max_clients = 2;
  Server server(c);
  TestClient a(server.port()), b(server.port());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 2; }));
  TestClient third(server.port());
  EXPECT_TRUE(third.closed_by_server());
  EXPECT_EQ(server.stats().refused, 1u);
  EXPECT_EQ(server.stats().clients.size(), 2u);
}

TEST(IgtlServer, FloodingClientIsReadAtTheBoundedRate) {
  ServerConfig c = any_port();
  c.max_read_rate = 500;
  Server server(c);
  TestClient flood(server.port());
  TestClient watcher(server.port());
  const auto m = TestClient::translation("Nobody", 1, 2, 3);
  const double start = test::wall_seconds();
  std::uint64_t sent = 0;
  while (test::wall_seconds() - start < 0.6)
    if (flood.try_send_raw(m)) ++sent;
  const double elapsed = test::wall_seconds() - start;
  server.publish_tool(Eigen::Vector3d(4, 5, 6), Eigen::Quaterniond::Identity(), 0);
  EXPECT_TRUE(watcher.receive_type("TRANSFORM")) << "a flood does not starve the other clients";
  const ServerStats s = server.stats();
  std::uint64_t read = 0;
  for (const auto& cs : s.clients) read += cs.received;
  EXPECT_GT(sent, read) << "the flooder sent more than the server read";
  // Token bucket: rate * time + burst (rate / 10), with a margin for the stats snapshot.
  EXPECT_LE(static_cast<double>(read), c.max_read_rate * (elapsed + 0.2) + c.max_read_rate / 10);
  EXPECT_GT(s.throttled, 0u);
}

TEST(IgtlServer, ClientThatDoesNotReadLosesMessagesNotThePublisher) {
  ServerConfig c = any_port();
  c.image_rate = 2000;
  c.max_queue_bytes = 256 << 10;
  Server server(c);
  TestClient stalled(server.port());  // never reads
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));
  std::vector<std::uint8_t> grey(320 * 240, 128);
  const double start = test::wall_seconds();
  while (test::wall_seconds() - start < 1.0) {
    server.publish_image(grey.data(), 320, 240, 1, 320, 0);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_TRUE(eventually([&] { return server.stats().dropped > 0; }));
  const ServerStats s = server.stats();
  ASSERT_EQ(s.clients.size(), 1u);
  EXPECT_GT(s.clients[0].dropped, 0u);
  TestClient late(server.port());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 2; }));
  server.publish_image(grey.data(), 320, 240, 1, 320, 0);
  server.publish_tool(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), 0);
  EXPECT_TRUE(late.receive_type("TRANSFORM", 3.0)) << "a stalled client does not block the others";
}

TEST(IgtlSessionFeed, ATickRecordBecomesToolContactAndStatus) {
  Server server(any_port());
  TestClient client(server.port());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));
  haptic::HapticSample s;
  s.time = 2.5;
  s.stylus = Eigen::Vector3d(3, 4, -1.5);
  s.proxy = Eigen::Vector3d(3, 4, 0);
  s.force = Eigen::Vector3d(0, 0, 0.75);
  s.depth = 1.5;
  s.contact = true;
  s.collision = haptic::CollisionMode::paper;
  s.force_source = haptic::ForceSource::roark;
  publish_sample(server, s, Rates{1000, 30, 29.5});
  auto t = client.receive_type("TRANSFORM");
  ASSERT_TRUE(t);
  ::igtl::Matrix4x4 m;
  TestClient::unpack<::igtl::TransformMessage>(*t)->GetMatrix(m);
  EXPECT_FLOAT_EQ(m[2][3], -1.5f);
  auto str = client.receive_type("STRING");
  ASSERT_TRUE(str);
  const auto kv = key_values(TestClient::unpack<::igtl::StringMessage>(*str)->GetString());
  EXPECT_EQ(kv.at("collision"), "paper");
  EXPECT_EQ(kv.at("force_source"), "roark");
  EXPECT_EQ(kv.at("t_s"), "2.500000");
  EXPECT_EQ(kv.at("depth_mm"), "1.500000");
  EXPECT_EQ(kv.at("fem_Hz"), "29.5");
}

TEST(IgtlServer, BgrFramesAreSentAsRgb) {
  ServerConfig c = any_port();
  Server server(c);
  TestClient client(server.port());
  ASSERT_TRUE(eventually([&] { return server.stats().clients.size() == 1; }));
  const std::vector<std::uint8_t> bgr = {10, 20, 30, 40, 50, 60, 0, 0};  // 2 x 1 pixels, stride 8
  server.publish_image(bgr.data(), 2, 1, 3, 8, 0, true);
  auto r = client.receive_type("IMAGE");
  ASSERT_TRUE(r);
  auto im = TestClient::unpack<::igtl::ImageMessage>(*r);
  const auto* px = static_cast<const std::uint8_t*>(im->GetScalarPointer());
  EXPECT_EQ(std::vector<std::uint8_t>(px, px + 6), (std::vector<std::uint8_t>{30, 20, 10, 60, 50, 40}));
  EXPECT_THROW(server.publish_image(bgr.data(), 2, 1, 4, 8, 0), std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::igtl
