#include "apps/session/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

namespace beatsim::session {
namespace fs = std::filesystem;

double safe_limit_of(const render::SessionLog& log, double given) {
  if (given > 0) return given;
  if (given < 0) throw std::invalid_argument("--safe-limit must be > 0 N");
  const auto it = log.meta.find("safe_force_N");
  if (it == log.meta.end()) return 1.5;
  try {
    const double v = std::stod(it->second);
    if (v > 0 && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument((log.dir / "meta.txt").string() + ": safe_force_N '" + it->second +
                              "' is not a positive number");
}

SessionReplay::SessionReplay(const fs::path& dir, const ReplayOptions& a)
    : options_(a),
      log_(render::read_session_log(dir)),
      limit_(safe_limit_of(log_, a.safe_limit)),
      speed_(a.speed) {
  if (!(a.fps > 0 && a.fps <= 1000)) throw std::invalid_argument("--fps must lie in (0, 1000]");
  if (!(a.speed > 0 && a.speed <= 100)) throw std::invalid_argument("--speed must lie in (0, 100]");
  if (!a.offscreen && (!a.screenshot.empty() || !a.frames.empty()))
    throw std::invalid_argument("--screenshot and --frames need --offscreen");
  const fs::path pvd = dir / "surface.pvd";
  if (!fs::exists(pvd)) throw std::invalid_argument(pvd.string() + ": the session has no surface series");
  for (const auto& [t, f] : render::read_pvd(pvd)) {
    surface_.times.push_back(t);
    surface_.files.push_back(f);
  }
  if (surface_.files.empty()) throw std::invalid_argument(pvd.string() + ": the surface series is empty");
  const render::PolyFrame first = render::read_vtp(surface_.files[0], "displacement");
  if (first.values.cols() != 3)
    throw std::invalid_argument(surface_.files[0].string() + ": 'displacement' must have 3 components");
  rest_.vertices = first.points - first.values;
  rest_.triangles = first.triangles;
  for (const auto& s : log_.samples) sample_times_.push_back(s.t);
  t0_ = log_.samples.front().t;
  t1_ = log_.samples.back().t;
  render::ViewerOptions opt;
  opt.offscreen = a.offscreen;
  opt.width = a.width;
  opt.height = a.height;
  opt.safe_force_N = limit_;
  opt.title = "beatsim replay: " + dir.string();
  viewer_ = std::make_unique<render::Viewer>(rest_, opt);
  const size_t step = std::max<size_t>(1, log_.samples.size() / 5000);
  Eigen::MatrixX3d path((log_.samples.size() + step - 1) / step, 3);
  for (size_t i = 0, r = 0; i < log_.samples.size(); i += step, ++r)
    path.row(static_cast<Eigen::Index>(r)) = log_.samples[i].stylus.transpose();
  viewer_->set_path(path);
  if (fs::exists(dir / "dots.pvd"))  // tracked points, when the session has them
    for (const auto& [t, f] : render::read_pvd(dir / "dots.pvd")) {
      dots_.times.push_back(t);
      dots_.files.push_back(f);
    }
}

SessionReplay::~SessionReplay() = default;

void SessionReplay::show(double t) {
  const int f = static_cast<int>(render::frame_at(surface_.times, t));
  if (f != surface_.loaded) {
    const render::PolyFrame frame = render::read_vtp(surface_.files[static_cast<size_t>(f)], "displacement");
    if (frame.points.rows() != rest_.vertices.rows() || frame.values.cols() != 3)
      throw std::invalid_argument(surface_.files[static_cast<size_t>(f)].string() +
                                  ": the surface changed its vertex count or lost 'displacement'");
    surface_.loaded = f;
    viewer_->set_surface(frame.points, frame.values.rowwise().norm());
  }
  if (!dots_.files.empty()) {
    const int df = static_cast<int>(render::frame_at(dots_.times, t));
    if (df != dots_.loaded) {
      const render::PolyFrame d = render::read_vtp(dots_.files[static_cast<size_t>(df)], "valid");
      valid_.resize(static_cast<size_t>(d.points.rows()));
      for (Eigen::Index i = 0; i < d.points.rows(); ++i) valid_[static_cast<size_t>(i)] = d.values(i, 0) != 0;
      viewer_->set_dots(d.points, valid_);
      dots_.loaded = df;
    }
  }
  const render::SessionSample& s = log_.samples[render::frame_at(sample_times_, t)];
  viewer_->set_tool({true, s.stylus, s.proxy, s.force, s.contact});
  char status[160];
  std::snprintf(status, sizeof status, "replay %.2f / %.2f s | x%.2g | %s", t - t0_, t1_ - t0_, speed_,
                playing_ ? "playing" : "paused");
  viewer_->set_hud({std::nan(""), std::nan(""), std::nan(""), status});
}

void SessionReplay::warn_once(double t) {
  if (viewer_->force_warning() && !warned_)
    std::cerr << "replay: WARNING t = " << t << " s: force above " << limit_ << " N\n";
  warned_ = viewer_->force_warning();
}

void SessionReplay::run_offscreen() {
  const ReplayOptions& a = options_;
  if (!a.frames.empty()) {
    const int n = static_cast<int>(std::floor((t1_ - t0_) * a.fps / speed_)) + 1;
    for (int i = 0; i < n; ++i) {
      const double t = t0_ + i * speed_ / a.fps;
      show(t);
      viewer_->render();
      viewer_->save_frame(a.frames, i);
      warn_once(t);
      if (i % 30 == 0) std::cerr << "replay: frame " << i << "/" << n << "\r" << std::flush;
    }
    std::cerr << "\n";
    std::cout << "frames " << a.frames << "/frame_*.png (" << n << ")\n";
  }
  if (!a.screenshot.empty()) {
    const double t = a.time >= 0 ? t0_ + a.time : t1_;
    show(std::min(t, t1_));
    viewer_->render();
    viewer_->screenshot(a.screenshot);
    warn_once(t);
    std::cout << "screenshot " << a.screenshot << "\n";
  }
}

void SessionReplay::run_interactive() {
  double t = options_.time >= 0 ? std::min(t0_ + options_.time, t1_) : t0_;
  auto last = std::chrono::steady_clock::now();
  auto tick = [&]() {
    const auto now = std::chrono::steady_clock::now();
    if (playing_) t = std::min(t1_, t + speed_ * std::chrono::duration<double>(now - last).count());
    last = now;
    if (t >= t1_) playing_ = false;
    show(t);
    return true;
  };
  auto key = [&](const std::string& k, render::SessionKey) {
    if (k == "space") playing_ = !playing_;
    if (k == "Left") t = std::max(t0_, t - 1);
    if (k == "Right") t = std::min(t1_, t + 1);
    if (k == "Home") t = t0_;
    if (k == "End") t = t1_;
    if (k == "plus" || k == "equal" || k == "KP_Add") speed_ = std::min(100.0, speed_ * 2);
    if (k == "minus" || k == "KP_Subtract") speed_ = std::max(1.0 / 16, speed_ / 2);
  };
  std::cerr << "replay: space play/pause | Left/Right seek 1 s | Home/End | +/- speed | q quit\n";
  viewer_->run(nullptr, tick, key, 1.0 / options_.fps);
}

}  // namespace beatsim::session
