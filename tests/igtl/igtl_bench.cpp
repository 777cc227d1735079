// OpenIGTLink figures: the cost of a publish call (the servo and model threads pay it), the
// latency from publish to a client's receipt (our client, and Debian's ReceiveClient read through
// a pipe), the same while another client floods the server, and a 1 kHz servo loop reading an
// IgtlDevice while its master floods it. Figures on a shared machine are upper bounds.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <thread>

#include "haptic/igtl/igtl_device.hpp"
#include "haptic/igtl/server.hpp"
#include "haptic/pipeline.hpp"
#include "haptic/servo_loop.hpp"
#include "tests/igtl/test_client.hpp"

extern char** environ;

namespace {

namespace bi = beatsim::igtl;  // ::igtl is OpenIGTLink's namespace
namespace haptic = beatsim::haptic;
namespace test = beatsim::test;
using beatsim::test::TestClient;

bi::ServerConfig fast_config() {
  bi::ServerConfig c;
  c.port = 0;
  c.pose_rate = 1000;
  return c;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

void report(benchmark::State& state, const std::vector<double>& latency_s) {
  state.counters["p50_ms"] = percentile(latency_s, 0.5) * 1e3;
  state.counters["p99_ms"] = percentile(latency_s, 0.99) * 1e3;
  state.counters["max_ms"] =
      latency_s.empty() ? std::nan("") : *std::max_element(latency_s.begin(), latency_s.end()) * 1e3;
  state.counters["samples"] = static_cast<double>(latency_s.size());
}

// A session thread publishing the tool pose at 1 kHz; records the longest publish call.
struct Publisher {
  bi::Server& server;
  std::atomic<bool> stop{false};
  std::atomic<double> longest_call_us{0};
  std::thread thread;
  explicit Publisher(bi::Server& s) : server(s) {
    thread = std::thread([this] {
      double longest = 0;
      for (int i = 0; !stop; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        server.publish_tool(Eigen::Vector3d(i % 100, 0, 50), Eigen::Quaterniond::Identity(), i * 1e-3);
        longest = std::max(
            longest,
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      longest_call_us = longest;
    });
  }
  ~Publisher() {
    stop = true;
    thread.join();
  }
};

std::vector<double> own_client_latency(bi::Server& server, int samples) {
  TestClient client(server.port());
  std::vector<double> latency;
  while (static_cast<int>(latency.size()) < samples) {
    auto r = client.receive_type("TRANSFORM", 2.0);
    if (!r) break;
    latency.push_back(r->received - r->timestamp);
  }
  return latency;
}

void BM_PublishTool(benchmark::State& state) {
  bi::Server server(fast_config());
  int i = 0;
  for (auto _ : state) server.publish_tool(Eigen::Vector3d(++i, 0, 0), Eigen::Quaterniond::Identity(), 0);
}
BENCHMARK(BM_PublishTool);

void BM_PublishSurface(benchmark::State& state) {  // 1089 vertices, 2048 triangles (33 x 33 grid)
  bi::ServerConfig c = fast_config();
  c.surface_rate = 1e9;  // every call copies
  bi::Server server(c);
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (int y = 0; y < 33; ++y)
    for (int x = 0; x < 33; ++x) v.emplace_back(x, y, 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      f.push_back({y * 33 + x, y * 33 + x + 1, (y + 1) * 33 + x});
      f.push_back({y * 33 + x + 1, (y + 1) * 33 + x + 1, (y + 1) * 33 + x});
    }
  for (auto _ : state) server.publish_surface(v, f, 0);
}
BENCHMARK(BM_PublishSurface);

void BM_LatencyOwnClient(benchmark::State& state) {
  for (auto _ : state) {
    bi::Server server(fast_config());
    Publisher pub(server);
    report(state, own_client_latency(server, 3000));
  }
}
BENCHMARK(BM_LatencyOwnClient)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LatencyOwnClientWhileFlooded(benchmark::State& state) {
  for (auto _ : state) {
    bi::Server server(fast_config());
    std::atomic<bool> stop{false};
    std::atomic<std::uint64_t> flood_sent{0};
    std::thread flood(
        [&] {  // sends TRANSFORMs as fast as TCP takes them (blocks when the server reads no more)
          TestClient f(server.port());
          const auto m = TestClient::translation("Flood", 1, 2, 3);
          while (!stop && f.send_raw(m.data(), m.size())) ++flood_sent;
        });
    std::vector<double> latency;
    double longest = 0;
    {
      Publisher pub(server);
      latency = own_client_latency(server, 3000);
      pub.stop = true;
      pub.thread.join();
      pub.thread = std::thread([] {});
      longest = pub.longest_call_us;
    }
    stop = true;
    flood.join();
    report(state, latency);
    const auto s = server.stats();
    state.counters["flood_sent"] = static_cast<double>(flood_sent);
    state.counters["throttled"] = static_cast<double>(s.throttled);
    state.counters["publish_max_us"] = longest;
  }
}
BENCHMARK(BM_LatencyOwnClientWhileFlooded)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// ReceiveClient prints "Time stamp: S.NNNNNNNNN" per message on stderr: the time its line reaches
// our end of a pipe, minus that stamp, is an upper bound of its receipt latency.
void BM_LatencyReceiveClient(benchmark::State& state) {
  const char* exe = IGTL_ReceiveClient;
  for (auto _ : state) {
    bi::Server server(fast_config());
    Publisher pub(server);
    int fds[2];
    if (pipe(fds) != 0) {
      state.SkipWithError("pipe");
      return;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    std::string port = std::to_string(server.port());
    char host[] = "127.0.0.1";
    char* argv[] = {const_cast<char*>(exe), host, port.data(), nullptr};
    pid_t pid = 0;
    if (posix_spawn(&pid, exe, &fa, nullptr, argv, environ) != 0) {
      state.SkipWithError("cannot start ReceiveClient");
      return;
    }
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    std::vector<double> latency;
    std::string pending;
    char buf[65536];
    const double end = test::wall_seconds() + 5;
    while (latency.size() < 3000 && test::wall_seconds() < end) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      const double now = test::wall_seconds();
      pending.append(buf, static_cast<std::size_t>(n));
      std::size_t at;
      while ((at = pending.find('\n')) != std::string::npos) {
        const std::string line = pending.substr(0, at);
        pending.erase(0, at + 1);
        if (line.rfind("Time stamp: ", 0) == 0) latency.push_back(now - std::stod(line.substr(12)));
      }
    }
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    ::close(fds[0]);
    report(state, latency);
  }
}
BENCHMARK(BM_LatencyReceiveClient)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The servo loop at 1 kHz with an IgtlDevice whose master streams TRANSFORMs as fast as TCP takes
// them, and a second client floods with another name: the servo timing floors. Argument 0: no
// flooding clients (the baseline on this machine), 1: flooded, 2: flooded with the servo thread
// asking for SCHED_FIFO as sessions do (the scheduling counter says whether it got it).
void BM_ServoWithIgtlDevice(benchmark::State& state) {
  const bool flooded = state.range(0) != 0;
  const bool realtime = state.range(0) == 2;
  for (auto _ : state) {
    bi::Server server(fast_config());
    bi::IgtlDeviceConfig dc;
    dc.name = "Master";
    bi::IgtlDevice device(server, dc);
    haptic::HapticPipeline pipeline(device.limits(), {}, 1e-3);
    haptic::LatestValue<haptic::ContactModel> models;
    haptic::ServoConfig sc;
    sc.realtime = realtime;
    haptic::ServoLoop loop(device, pipeline, models, sc);
    device.open();
    std::atomic<bool> stop{false};
    TestClient master(server.port()), other(server.port());
    auto flood = [&](TestClient* c, const char* name) {
      for (int i = 0; !stop; ++i) {
        const auto m = TestClient::translation(name, i % 50, 0, 100);
        if (!c->send_raw(m.data(), m.size())) break;
      }
    };
    std::thread t1, t2;
    if (flooded) {
      t1 = std::thread(flood, &master, "Master");
      t2 = std::thread(flood, &other, "Other");
    }
    loop.run(2.0);
    stop = true;
    ::shutdown(master.fd(), SHUT_RDWR);  // unblocks a send waiting for the throttled server
    ::shutdown(other.fd(), SHUT_RDWR);
    if (flooded) {
      t1.join();
      t2.join();
    }
    device.close();
    const auto t = loop.stats();
    const auto s = server.stats();
    state.counters["ticks"] = static_cast<double>(t.ticks_total);
    state.counters["within_0.2ms"] = t.within_fraction;
    state.counters["missed_2ms"] = static_cast<double>(t.ticks_missed);
    state.counters["skipped"] = static_cast<double>(t.deadlines_skipped);
    state.counters["compute_p99_us"] = t.compute_us_p99;
    state.counters["compute_max_us"] = t.compute_us_max;
    state.counters["poses_taken"] = static_cast<double>(s.device_accepted);
    state.counters["rejected_name"] = static_cast<double>(s.device_rejected_name);
    state.SetLabel(t.scheduling);
  }
}
BENCHMARK(BM_ServoWithIgtlDevice)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
