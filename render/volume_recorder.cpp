#include "render/volume_recorder.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <system_error>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace beatsim::render {

VolumeRecorder::VolumeRecorder(const std::filesystem::path& dir, mesh::TetMesh mesh, FieldsFn fields,
                               VolumeRecorderOptions options)
    : dir_(dir),
      pvd_(dir / "volume.pvd"),
      mesh_(std::move(mesh)),
      fields_(std::move(fields)),
      options_(options) {
  if (!(options_.rate_hz >= 0) || !std::isfinite(options_.rate_hz))
    throw std::invalid_argument("--vtk-rate: the volume output rate must be >= 0 Hz (0: every FEM refresh)");
  if (options_.queue < 1)
    throw std::invalid_argument("volume recorder: the queue must hold at least 1 state");
  if (mesh_.node_count() < 4 || mesh_.tet_count() < 1)
    throw std::invalid_argument("volume recorder: " + dir.string() + ": the mesh is empty");
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(dir_.string() + ": cannot create the output directory: " + ec.message());
  series_ = std::make_unique<PvdSeries>(pvd_);
  series_->flush();  // a valid (empty) series from the start
  spare_.resize(options_.queue);
  for (auto& b : spare_) b.setZero(3 * mesh_.node_count());  // touched now: no page faults in offer()
  worker_ = std::thread([this] { work(); });
}

VolumeRecorder::~VolumeRecorder() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports
  }
}

bool VolumeRecorder::offer(double t, const Eigen::VectorXd& u) {
  if (!std::isfinite(t) || u.size() != 3 * mesh_.node_count()) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  if (closing_ || error_) return false;
  if (any_kept_ &&
      (t <= last_kept_ || (options_.rate_hz > 0 && t - last_kept_ < 1 / options_.rate_hz - 1e-9)))
    return false;
  if (queue_.size() >= options_.queue) {
    ++dropped_;
    return false;
  }
  State s;
  s.t = t;
  if (!spare_.empty()) {
    s.u = std::move(spare_.back());
    spare_.pop_back();
  }
  s.u = u;  // reuses the spare buffer's storage (same size)
  queue_.push_back(std::move(s));
  last_kept_ = t;
  any_kept_ = true;
  wake_.notify_one();
  return true;
}

namespace {
// The writer keeps off the servo loop's CPU: session::SessionRunner pins the servo thread to the
// last allowed CPU and the other stages to the rest, so the writer takes the rest too, at nice 10
// (the FEM refresh it records goes first; when it falls behind, states are dropped, not waited for).
void leave_the_servo_cpu() {
#ifdef __linux__
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) >= 2) {
    int last = -1;
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) last = c;
    CPU_CLR(last, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
#endif
}
}  // namespace

void VolumeRecorder::work() {
  leave_the_servo_cpu();
  for (;;) {
    State s;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing and drained
      s = std::move(queue_.front());
      queue_.pop_front();
    }
    try {
      VolumeFields f;
      if (fields_) f = fields_(mesh_, s.u);
      if (f.displacement.size() == 0)
        f.displacement = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
            s.u.data(), mesh_.node_count(), 3);
      char name[32];
      std::snprintf(name, sizeof name, "volume_%05zu.vtu", written_);
      write_vtu(dir_ / name, mesh_, f, Compression::lz4);  // live: CPU over disk
      std::lock_guard<std::mutex> lock(mutex_);
      series_->add(s.t, name);
      ++written_;
      if (written_ % 10 == 0) series_->flush();  // a crash still leaves a readable series
      spare_.push_back(std::move(s.u));
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      queue_.clear();
      return;
    }
  }
}

void VolumeRecorder::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) {
      if (error_) std::rethrow_exception(error_);
      return;
    }
    closing_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  closed_ = true;
  series_->flush();
  if (error_) std::rethrow_exception(error_);
}

std::size_t VolumeRecorder::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::size_t VolumeRecorder::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

}  // namespace beatsim::render
