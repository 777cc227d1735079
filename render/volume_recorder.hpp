// render/volume_recorder.hpp
// Records a session's volume: the model thread offers the FEM's full nodal displacement field with
// its session time; a worker thread turns each kept state into fields (a function supplied by the
// caller, so render needs no fem) and writes DIR/volume_%05d.vtu plus DIR/volume.pvd with the true
// times, as the session runs.
// Memory: a state is 3N doubles (18 519-node membrane: 444 kB). Writing as we go keeps at most
// `queue` states in flight (default 8: 3.6 MB) instead of 600 for a 60 s session at 10 Hz
// (267 MB); a state offered while the queue is full is dropped and counted, never waited for, so
// the model thread (and the servo loop behind it) is never blocked by the disk. Disk: LZ4 .vtu,
// about 2.5 MB per membrane step (1.5 GB for that session); the writer runs off the servo CPU.
#pragma once

#include <Eigen/Core>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "mesh/tet_mesh.hpp"
#include "render/vtk_io.hpp"

namespace beatsim::render {

class PvdSeries;

struct VolumeRecorderOptions {
  double rate_hz = 10;    // at most this many states per session second (0: every offered state)
  std::size_t queue = 8;  // states waiting for the writer at most
};

class VolumeRecorder {
 public:
  // (the recorder's mesh, u: 3N mm node-major) -> the fields written with it; runs on the writer
  // thread. Empty: the displacement only.
  using FieldsFn = std::function<VolumeFields(const mesh::TetMesh& mesh, const Eigen::VectorXd& u)>;

  // Creates dir. Throws std::invalid_argument for a bad rate or queue, std::runtime_error when dir
  // cannot be created.
  VolumeRecorder(const std::filesystem::path& dir, mesh::TetMesh mesh, FieldsFn fields = {},
                 VolumeRecorderOptions options = {});
  ~VolumeRecorder();  // close(), errors swallowed (call close() to see them)
  VolumeRecorder(const VolumeRecorder&) = delete;
  VolumeRecorder& operator=(const VolumeRecorder&) = delete;

  // Model thread. Keeps the state when t is at least 1/rate after the last kept one (the first is
  // always kept) and the queue has room; returns whether it was kept. Ignores non-finite or
  // non-increasing times and wrongly sized u (counted as skipped). Never blocks on the writer.
  bool offer(double t, const Eigen::VectorXd& u);

  // Writes what is queued, the .pvd, and stops the writer. Rethrows the writer's first error
  // (e.g. a non-finite field, std::invalid_argument naming the file). Idempotent.
  void close();

  std::size_t written() const;
  std::size_t dropped() const;  // kept by the rate but the queue was full
  const std::filesystem::path& pvd_file() const { return pvd_; }
  const mesh::TetMesh& mesh() const { return mesh_; }

 private:
  struct State {
    double t = 0;
    Eigen::VectorXd u;
  };
  void work();

  std::filesystem::path dir_, pvd_;
  mesh::TetMesh mesh_;
  FieldsFn fields_;
  VolumeRecorderOptions options_;
  std::unique_ptr<PvdSeries> series_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<State> queue_;
  std::vector<Eigen::VectorXd> spare_;  // buffers returned by the writer, reused by offer()
  double last_kept_ = 0;
  bool any_kept_ = false, closing_ = false, closed_ = false;
  std::size_t written_ = 0, dropped_ = 0;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace beatsim::render
