// The OpenIGTLink example clients shipped in Debian's openigtlink-examples, built from the
// package's sources, against beatsim's server on the loopback: what ReceiveClient and
// PolyDataClient print is what was published; what TrackerClient sends (and prints) arrives in
// IgtlDevice as the master pose.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "haptic/igtl/igtl_device.hpp"
#include "haptic/igtl/server.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace beatsim::igtl {
namespace {

// Runs `exe args...` for `seconds` with stdout and stderr into one file, then stops it (SIGTERM
// to this child only) and returns what it printed.
std::string run_for(const std::string& exe, const std::vector<std::string>& args, double seconds,
                    const std::filesystem::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return "spawn failed";
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string example(const char* path) {
  if (!path || !std::filesystem::exists(path)) return {};
  return path;
}

#ifndef IGTL_ReceiveClient
#define IGTL_ReceiveClient nullptr
#endif
#ifndef IGTL_TrackerClient
#define IGTL_TrackerClient nullptr
#endif
#ifndef IGTL_PolyDataClient
#define IGTL_PolyDataClient nullptr
#endif
#define REQUIRE_EXAMPLE(exe)                                        \
  if (exe.empty())                                                  \
  GTEST_SKIP() << "SKIPPED: openigtlink-examples is not installed " \
                  "(/usr/share/doc/openigtlink-examples; .ci/install-deps)"

ServerConfig any_port() {
  ServerConfig c;
  c.port = 0;
  return c;
}

TEST(IgtlExampleClients, ReceiveClientPrintsWhatTheSessionPublishes) {
  const std::string exe = example(IGTL_ReceiveClient);
  REQUIRE_EXAMPLE(exe);
  Server server(any_port());
  std::atomic<bool> stop{false};
  std::thread session([&] {  // a session's publishers at their own rates
    const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {10, 0, 1}, {0, 10, 2}};
    const std::vector<Eigen::Vector3i> f = {{0, 1, 2}};
    std::vector<std::uint8_t> grey(64 * 48, 90);
    Status st;
    st.force = Eigen::Vector3d(0, 0, 0.412);
    st.contact = true;
    st.set_modes("robust", "fem");
    for (int i = 0; !stop; ++i) {
      st.time = i * 1e-3;
      server.publish_tool(Eigen::Vector3d(12.5, -3.25, 40), Eigen::Quaterniond::Identity(), st.time);
      server.publish_contact(Eigen::Vector3d(1.5, 2.5, -0.75), true, st.time);
      server.publish_status(st);
      server.publish_surface(v, f, st.time);
      server.publish_image(grey.data(), 64, 48, 1, 64, st.time);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const auto log = test::scratch_dir("receive") / "ReceiveClient.txt";
  const std::string out = run_for(exe, {"127.0.0.1", std::to_string(server.port())}, 1.5, log);
  stop = true;
  session.join();
  std::cout << "ReceiveClient transcript (first 1500 characters):\n" << out.substr(0, 1500) << "\n";
  EXPECT_NE(out.find("Receiving TRANSFORM data type."), std::string::npos);
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(12\.5\s)"))) << "the tool's x translation in the matrix";
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(-3\.25\s)")));
  EXPECT_NE(out.find("Receiving POINT data type."), std::string::npos);
  EXPECT_NE(out.find("Position  : ( 1.500000, 2.500000, -0.750000 )"), std::string::npos);
  EXPECT_NE(out.find("Name      : Contact"), std::string::npos);
  EXPECT_NE(out.find("Receiving STRING data type."), std::string::npos);
  EXPECT_NE(out.find("force_z_N=0.412000"), std::string::npos);
  EXPECT_NE(out.find("collision=robust"), std::string::npos);
  EXPECT_NE(out.find("Receiving IMAGE data type."), std::string::npos);
  EXPECT_NE(out.find("Dimensions            : (64, 48, 1)"), std::string::npos);
  EXPECT_NE(out.find("Scalar Type           : 3"), std::string::npos) << "8-bit unsigned";
  EXPECT_NE(out.find("Receiving : POLYDATA"), std::string::npos)
      << "ReceiveClient names POLYDATA and skips it";
  EXPECT_EQ(server.stats().closed_bad_header + server.stats().closed_bad_body, 0u);
}

TEST(IgtlExampleClients, PolyDataClientGetsTheSurface) {
  const std::string exe = example(IGTL_PolyDataClient);
  REQUIRE_EXAMPLE(exe);
  Server server(any_port());
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {10, 0, 1.5}, {0, 10, -2}, {10, 10, 0.25}};
  const std::vector<Eigen::Vector3i> f = {{0, 1, 2}, {1, 3, 2}};
  server.publish_surface(v, f, 0);
  server.publish_tool(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity(), 0);  // not for a query client
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto log = test::scratch_dir("polydata") / "PolyDataClient.txt";
  const std::string out = run_for(exe, {"127.0.0.1", std::to_string(server.port())}, 1.2, log);
  std::cout << "PolyDataClient transcript (first 800 characters):\n" << out.substr(0, 800) << "\n";
  EXPECT_NE(out.find("Receiving POLYDATA data type."), std::string::npos);
  EXPECT_NE(out.find("point[1] = (10, 0, 1.5)"), std::string::npos);
  EXPECT_NE(out.find("point[3] = (10, 10, 0.25)"), std::string::npos);
  // The example prints a cell's first id twice: triangle (1, 3, 2) reads "(1, 1, 3, 2)".
  EXPECT_NE(out.find("cell[1] = (1, 1, 3, 2)"), std::string::npos);
  EXPECT_EQ(out.find("Invalid response"), std::string::npos) << "a query client gets only its answers";
}

// TrackerClient prints each matrix it sends (igtl::PrintMatrix: four rows of four comma-separated
// numbers between lines of '=').
std::vector<Eigen::Vector3d> printed_translations(const std::string& out) {
  std::vector<Eigen::Vector3d> t;
  std::stringstream in(out);
  std::string line;
  std::vector<std::array<double, 4>> rows;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::stringstream ls(line);
    std::array<double, 4> r{};
    if (ls >> r[0] >> r[1] >> r[2] >> r[3]) {
      rows.push_back(r);
      if (rows.size() == 4) {
        t.emplace_back(rows[0][3], rows[1][3], rows[2][3]);
        rows.clear();
      }
    } else {
      rows.clear();
    }
  }
  return t;
}

TEST(IgtlExampleClients, TrackerClientDrivesTheDevice) {
  const std::string exe = example(IGTL_TrackerClient);
  REQUIRE_EXAMPLE(exe);
  Server server(any_port());
  IgtlDeviceConfig dc;
  dc.name = "Tracker";  // TrackerClient's device name
  IgtlDevice device(server, dc);
  device.open();
  std::vector<Eigen::Vector3d> seen;
  std::atomic<bool> stop{false};
  std::thread servo([&] {  // a servo loop at about 1 kHz: read, write a force
    haptic::DeviceState s;
    while (!stop) {
      device.read(s);
      if (!device.stale() && (seen.empty() || (s.position - seen.back()).norm() > 1e-6))
        seen.push_back(s.position);
      device.write_force(Eigen::Vector3d(0, 0, 0.5));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const auto log = test::scratch_dir("tracker") / "TrackerClient.txt";
  const std::string out = run_for(exe, {"127.0.0.1", std::to_string(server.port()), "50"}, 1.5, log);
  stop = true;
  servo.join();
  device.close();
  const auto sent = printed_translations(out);
  ASSERT_GE(sent.size(), 10u) << out.substr(0, 400);
  ASSERT_GE(seen.size(), 10u);
  // Every pose the device took is one TrackerClient sent (printed with 6 significant digits).
  for (const auto& p : seen) {
    double best = 1e9;
    for (const auto& q : sent) best = std::min(best, (p - q).norm());
    EXPECT_LT(best, 1e-3) << p.transpose();
  }
  EXPECT_GE(server.stats().device_accepted, seen.size());
  EXPECT_EQ(server.stats().device_rejected_name, 0u);
}

}  // namespace
}  // namespace beatsim::igtl
