// Experiment 5.2 (tracking a point on the textured foam heart in 3-D) and the beating heart
// (paper Fig. 11) with prediction of the target's motion, beyond the paper.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "apps/experiments/experiments.hpp"
#include "mesh/scene.hpp"
#include "render/charts.hpp"
#include "render/vtk_io.hpp"
#include "vision/camera.hpp"
#include "vision/motion_prediction.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/sequence.hpp"
#include "vision/ssd_tracker.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/renderer.hpp"

namespace beatsim::app::experiments {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

vision::HeartPatchShape shape_of(const mesh::Scene& scene) {
  if (scene.kind != mesh::SceneKind::heart_patch)
    throw std::invalid_argument(scene.source.string() + ": the heart experiments need a heart_patch scene");
  return {scene.heart.length, scene.heart.width, scene.heart.dome_height};
}

Eigen::Vector2d left_pixel(const vision::StereoRig& rig, const Eigen::Vector3d& world) {
  return vision::project(rig.left, vision::world_to_left(rig, world));
}

struct Track {
  std::vector<double> time;
  Eigen::MatrixX3d tracked, truth;
  std::vector<std::uint8_t> valid;
  std::vector<double> sharpness;
};

// Renders the twin through `state_at` and follows the material point uv0 with the SSD tracker.
// Frames in [occlude_from, occlude_to) are hidden from the tracker (an instrument over the target);
// afterwards it is re-seeded where `reseed` predicts the target.
// `observe(t, p)` sees every valid track as it is made.
template <class StateAt, class Reseed, class Observe>
Track follow(const std::string& name, const vision::StereoRig& rig, const vision::Rectifier& rectifier,
             const Options& o, const std::shared_ptr<const vision::HeartTexture>& texture, StateAt&& state_at,
             int frames, double fps, double occlude_from, double occlude_to, Reseed&& reseed,
             Observe&& observe) {
  vision::Imaging imaging;
  imaging.supersample = o.supersample;
  const vision::TwinRenderer renderer(rig, imaging);
  vision::SsdTracker tracker(rectifier);
  const Eigen::Vector2d uv0(0, 0);  // the vessel through the patch centre
  Track tr;
  tr.tracked.setZero(frames, 3);
  tr.truth.setZero(frames, 3);
  bool lost = false;
  for (int i = 0; i < frames; ++i) {
    const double t = i / fps;
    const vision::HeartSurface surface(texture, state_at(t));
    const Eigen::Vector3d truth = surface.position(uv0);
    tr.time.push_back(t);
    tr.truth.row(i) = truth.transpose();
    if (t >= occlude_from && t < occlude_to) {
      tr.valid.push_back(0);
      tr.sharpness.push_back(0);
      lost = true;
      continue;
    }
    const auto seed = static_cast<std::uint64_t>(o.seed) * 100000 + static_cast<std::uint64_t>(i);
    const auto images = renderer.render(surface, seed, vision::jittered_lighting(0.03, seed),
                                        vision::jittered_lighting(0.03, seed + 7));
    const vision::TrackedPoint& p =
        (i == 0 || lost)
            ? tracker.init(images.left, images.right, left_pixel(rig, i == 0 ? truth : reseed(t)))
            : tracker.track(images.left, images.right);
    lost = false;
    tr.valid.push_back(p.valid);
    tr.sharpness.push_back(p.quality);
    tr.tracked.row(i) = p.world.transpose();
    if (p.valid) observe(t, p.world);
    if (i % 30 == 0 || i + 1 == frames)
      progress(name, "frame " + std::to_string(i + 1) + "/" + std::to_string(frames) + ", error " +
                         std::to_string((p.world - truth).norm()) + " mm" + (p.valid ? "" : " (lost)"));
  }
  return tr;
}

double tracking_rms(const Track& tr, int* valid_count = nullptr) {
  std::vector<double> e;
  for (size_t i = 0; i < tr.valid.size(); ++i)
    if (tr.valid[i])
      e.push_back(
          (tr.tracked.row(static_cast<Eigen::Index>(i)) - tr.truth.row(static_cast<Eigen::Index>(i))).norm());
  if (valid_count) *valid_count = static_cast<int>(e.size());
  return e.empty() ? kNaN : rms(e);
}

void write_track_csv(const std::filesystem::path& file, const Track& tr,
                     const Eigen::MatrixX3d* predicted = nullptr) {
  std::ofstream csv(file);
  csv.precision(8);
  csv << "time_s,tracked_x_mm,tracked_y_mm,tracked_z_mm,true_x_mm,true_y_mm,true_z_mm,valid,sharpness";
  if (predicted) csv << ",predicted_x_mm,predicted_y_mm,predicted_z_mm";
  csv << "\n";
  for (size_t i = 0; i < tr.time.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    csv << tr.time[i] << "," << tr.tracked(k, 0) << "," << tr.tracked(k, 1) << "," << tr.tracked(k, 2) << ","
        << tr.truth(k, 0) << "," << tr.truth(k, 1) << "," << tr.truth(k, 2) << "," << int(tr.valid[i]) << ","
        << tr.sharpness[i];
    if (predicted) csv << "," << (*predicted)(k, 0) << "," << (*predicted)(k, 1) << "," << (*predicted)(k, 2);
    csv << "\n";
  }
}

// The tracked point as a .pvd series of one-point .vtp files, with true timestamps.
std::filesystem::path write_track_pvd(const std::filesystem::path& dir, const std::string& stem,
                                      const Track& tr) {
  render::PvdSeries pvd(dir / (stem + ".pvd"));
  for (size_t i = 0; i < tr.time.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    // The tracked point, and the true one where it is known (not on recorded frames).
    const bool truth = tr.truth.row(k).allFinite();
    Eigen::MatrixX3d pts(truth ? 2 : 1, 3);
    pts.row(0) = tr.tracked.row(k);
    if (truth) pts.row(1) = tr.truth.row(k);
    std::vector<std::uint8_t> valid{tr.valid[i]};
    if (truth) valid.push_back(1);
    const std::string file = stem + "_" + std::to_string(i) + ".vtp";
    render::write_points_vtp(dir / file, pts, valid);
    pvd.add(tr.time[i], file);
  }
  pvd.flush();
  return pvd.file();
}

// Reads the x, y, z columns (1-3) of a CSV "frame,<x>,<y>,<z>[,...]" whose header is `header`
// (or, with `prefix`, starts with it), naming the file and line of anything malformed.
std::vector<Eigen::Vector3d> read_xyz_csv(const std::filesystem::path& file, const std::string& header,
                                          bool prefix) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read");
  std::string line;
  std::getline(in, line);
  if (prefix ? line.rfind(header, 0) != 0 : line != header)
    throw std::invalid_argument(file.string() + ": expected a header " + (prefix ? "starting '" : "'") +
                                header + "', got '" + line + "'");
  std::vector<Eigen::Vector3d> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    for (double& x : v) {
      if (!std::getline(ss, cell, ','))
        throw std::invalid_argument(file.string() + ": line " + std::to_string(n) + " is short");
      try {
        x = std::stod(cell);
      } catch (const std::logic_error&) {
        throw std::invalid_argument(file.string() + ": line " + std::to_string(n) + ": '" + cell +
                                    "' is not a number");
      }
    }
    rows.emplace_back(v[1], v[2], v[3]);
  }
  return rows;
}

// Real recorded heart-surface motion (SOURCES.md 9): the POI column of the UESTC CSVs, mean
// removed, at an assumed 25 fps (the data do not state their rate).
std::function<Eigen::Vector3d(double)> recorded_motion(const std::string& which) {
  std::filesystem::path file = which;
  if (which == "uestc-invivo" || which == "uestc-phantom") {
    const char* env = std::getenv("BEATSIM_DATA");
    const std::filesystem::path data =
        env ? env : std::filesystem::path(mesh::assets_dir()) / ".." / ".." / "shared" / "data";
    file = data / "heart_motion_3d_trajectories_uestc" /
           (which == "uestc-invivo" ? "measuresInvivo.csv" : "measuresPhantom.csv");
  }
  if (!std::filesystem::exists(file))
    throw std::invalid_argument("--motion " + which + ": cannot read " + file.string());
  std::vector<Eigen::Vector3d> p = read_xyz_csv(file, "frame,poi_x,poi_y,poi_z", true);
  if (p.size() < 50) throw std::invalid_argument(file.string() + ": fewer than 50 samples");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : p) mean += q;
  mean /= static_cast<double>(p.size());
  for (auto& q : p) q -= mean;
  return [p](double t) {
    const double f = std::clamp(t * 25.0, 0.0, static_cast<double>(p.size() - 1));
    const auto i = std::min(static_cast<size_t>(f), p.size() - 2);
    const double a = f - static_cast<double>(i);
    return Eigen::Vector3d((1 - a) * p[i] + a * p[i + 1]);
  };
}

// Follows the pixel `seed_px` ("U,V", first left image as recorded) through recorded frames with
// the SSD tracker; with no truth, the truth columns repeat the track.
Track follow_recorded(const std::string& name, const Options& o, const vision::StereoRig& rig,
                      const vision::Rectifier& rectifier) {
  const auto comma = o.seed_px.find(',');
  Eigen::Vector2d seed;
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    seed = {std::stod(o.seed_px.substr(0, comma)), std::stod(o.seed_px.substr(comma + 1))};
  } catch (const std::logic_error&) {
    throw std::invalid_argument("--seed-px '" + o.seed_px +
                                "': expected U,V, a pixel of the first left image");
  }
  if (!(o.fps > 0)) throw std::invalid_argument("--fps must be positive");
  vision::StereoSequence frames = o.stereo_video.empty()
                                      ? vision::StereoSequence::pair(o.left, o.right)
                                      : vision::StereoSequence::side_by_side(o.stereo_video);
  vision::SsdTracker tracker(rectifier);
  Track tr;
  std::vector<Eigen::Vector3d> points;
  cv::Mat left, right;
  for (int i = 0; frames.next(left, right); ++i) {
    if (left.cols != rig.image_width || left.rows != rig.image_height)
      throw std::invalid_argument(frames.describe() + ": frame " + std::to_string(i) + " is " +
                                  std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                                  ", the rig says " + std::to_string(rig.image_width) + "x" +
                                  std::to_string(rig.image_height));
    const vision::TrackedPoint& p = i == 0 ? tracker.init(left, right, seed) : tracker.track(left, right);
    tr.time.push_back(i / o.fps);
    tr.valid.push_back(p.valid);
    tr.sharpness.push_back(p.quality);
    points.push_back(p.world);
    if (i % 30 == 0) progress(name, "recorded frame " + std::to_string(i + 1) + (p.valid ? "" : " (lost)"));
  }
  if (points.empty()) throw std::invalid_argument(frames.describe() + ": no frames");
  tr.tracked.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i)
    tr.tracked.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  tr.truth = tr.tracked;
  return tr;
}

// Reads a robot CSV "frame,x_mm,y_mm,z_mm" (commanded positions, frames 0, 1, ...).
Eigen::MatrixX3d read_robot_csv(const std::string& file) {
  const std::vector<Eigen::Vector3d> rows = read_xyz_csv(file, "frame,x_mm,y_mm,z_mm", false);
  Eigen::MatrixX3d m(static_cast<Eigen::Index>(rows.size()), 3);
  for (size_t i = 0; i < rows.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return m;
}

// What both heart experiments set up: the scene's patch, the rig, its rectifier, the texture.
struct HeartSetup {
  mesh::Scene scene;
  vision::HeartPatchShape shape;
  vision::StereoRig rig;
  std::unique_ptr<vision::Rectifier> rectifier;
  std::shared_ptr<const vision::HeartTexture> texture;
  std::filesystem::path dir;

  HeartSetup(const Options& o, const char* name)
      : scene(mesh::load_scene(o.scene.empty() ? "heart_patch" : o.scene, o.overrides)),
        shape(shape_of(scene)),
        rig(vision::read_rig(!o.rig.empty() ? o.rig : scene.rig.string())),
        rectifier(std::make_unique<vision::Rectifier>(rig)),
        texture(std::make_shared<const vision::HeartTexture>(shape, o.seed + 6)),
        dir(o.out / name) {
    std::filesystem::create_directories(dir);
  }
};

// Recorded frames: the commanded motion (robot CSV) is the reference, compared as displacement
// from the first frame since the robot's and the rig's origins differ.
Track follow_recorded_against_robot(const char* name, const Options& o, const HeartSetup& h) {
  Track tr = follow_recorded(name, o, h.rig, *h.rectifier);
  tr.truth.setConstant(kNaN);
  if (!o.robot_csv.empty()) {
    const Eigen::MatrixX3d cmd = read_robot_csv(o.robot_csv);
    if (cmd.rows() < tr.tracked.rows()) throw std::invalid_argument(o.robot_csv + ": fewer rows than frames");
    for (Eigen::Index i = 0; i < tr.tracked.rows(); ++i)
      tr.truth.row(i) = tr.tracked.row(0) + cmd.row(i) - cmd.row(0);
  }
  return tr;
}

// The twin's patch moved along the paper's trajectory, rendered and tracked.
Track follow_paper_trajectory(const char* name, const Options& o, const HeartSetup& h,
                              const vision::PaperTrajectory& traj, int frames, double fps) {
  return follow(
      name, h.rig, *h.rectifier, o, h.texture,
      [&](double t) {
        vision::HeartState s;
        s.t = traj.position(t);
        return s;
      },
      frames, fps, 1e9, 1e9, [](double) { return Eigen::Vector3d::Zero(); },
      [](double, const Eigen::Vector3d&) {});
}

// The experiment's report section; the charts it draws are added to r.files.
std::string trajectory_report(const char* name, const Options& o, const HeartSetup& h, const Track& tr,
                              double speed, bool recorded, double err, int valid, Result& r) {
  const int frame_count = static_cast<int>(tr.time.size());
  std::ostringstream md;
  md << "## Experiment 5.2: tracking a point in 3-D\n\n"
     << "The textured foam heart patch moves on x = 10 cos t, y = 10 sin t, z = 10 (cos t + sin t) mm at "
     << speed << " mm/s; the SSD tracker (20 x 20 template, scanline search) follows the vessel at the "
     << "patch centre over " << frame_count << " frames" << (recorded ? " (recorded frames)" : "")
     << ".\n\n- 3-D tracking RMS error: " << err << " mm (" << valid << "/" << frame_count
     << " frames valid)\n";
  if (o.charts && tr.truth.allFinite()) {
    const auto files =
        render::write_trajectory_charts(h.dir / "figure9", tr.time, tr.tracked, tr.truth, tr.valid,
                                        recorded ? "commanded (robot)" : "true (twin)");
    for (const auto& f : files) {
      md << "![" << f.stem().string() << "](" << name << "/" << f.filename().string() << ") ";
      r.files.push_back(f);
    }
    md << "\n";
  }
  md << "\nTable: `" << name << "/trajectory.csv`; ParaView series: `" << name << "/trajectory.pvd`.\n\n";
  return md.str();
}

}  // namespace

Result trajectory(const Options& o) {
  constexpr const char* kName = "trajectory";
  const HeartSetup h(o, kName);
  const vision::PaperTrajectory traj;  // x = 10 cos, y = 10 sin, z = 10 (cos + sin) mm at 50 mm/s
  // 60 frames a loop (about 34 fps at 50 mm/s); --quick follows the first third of the loop.
  const double fps = 60 / traj.period();
  const int frames = o.quick ? 20 : 60;
  if (o.left.empty() && o.stereo_video.empty())
    progress(kName, "the paper's trajectory: " + std::to_string(frames) + " frames at " +
                        std::to_string(fps) + " fps, " + std::to_string(traj.speed) + " mm/s");
  const bool recorded = !o.left.empty() || !o.stereo_video.empty();
  const Track tr = recorded ? follow_recorded_against_robot(kName, o, h)
                            : follow_paper_trajectory(kName, o, h, traj, frames, fps);
  const int frame_count = static_cast<int>(tr.time.size());
  const int valid = static_cast<int>(std::count(tr.valid.begin(), tr.valid.end(), 1));
  const double err = tr.truth.allFinite() ? tracking_rms(tr) : kNaN;
  Result r;
  r.metrics["trajectory.rms_mm"] = err;
  r.metrics["trajectory.valid_fraction"] = valid / static_cast<double>(frame_count);
  write_track_csv(h.dir / "trajectory.csv", tr);
  r.files.push_back(h.dir / "trajectory.csv");
  r.files.push_back(write_track_pvd(h.dir, "trajectory", tr));
  r.report = trajectory_report(kName, o, h, tr, traj.speed, recorded, err, valid, r);
  return r;
}

namespace {

// The beating experiment's timing: frames at the camera rate, the predictor's warm-up, and the
// occlusion (an instrument over the target).
struct BeatPlan {
  double fps;
  int frames;
  double warmup, occlude_from, occlude_to;
};

BeatPlan beat_plan(const Options& o, const mesh::Scene& scene, bool recorded) {
  const double fps = recorded ? o.fps : scene.rates.camera;
  const double seconds = o.quick ? 8.0 : 20.0;
  const double occlude_from = o.quick ? 6.0 : 14.0;
  return {fps, static_cast<int>(seconds * fps), o.quick ? 4.0 : 10.0, occlude_from, occlude_from + 0.5};
}

// The patch's motion: the synthetic pulsatile heart, or a recorded surface motion moved rigidly.
std::function<vision::HeartState(double)> beat_motion(const Options& o, const vision::HeartPatchShape& shape,
                                                      std::string& text) {
  if (o.motion == "synthetic") {
    const vision::BeatingMotion beat;
    text = "a pulsatile beating heart (" + std::to_string(beat.heart_rate) +
           " Hz with harmonics, respiration " + std::to_string(beat.respiration_rate) +
           " Hz, bulging and drifting)";
    return [beat, shape](double t) { return beat.state(shape, t); };
  }
  const auto path = recorded_motion(o.motion);
  text = "recorded heart-surface motion '" + o.motion + "' (UESTC, assumed 25 fps) as a rigid motion";
  return [path](double t) {
    vision::HeartState s;
    s.t = path(t);
    return s;
  };
}

// Stabilised frame: the robot follows the prediction made from tracks one camera frame old.
Eigen::MatrixX3d predicted_one_frame_ahead(const Track& tr, int frames, double fps) {
  Eigen::MatrixX3d predicted(frames, 3);
  vision::MotionPredictor p;
  size_t k = 0;
  for (int i = 0; i < frames; ++i) {
    for (; k < tr.time.size() && tr.time[k] <= tr.time[static_cast<size_t>(i)] - 1.0 / fps + 1e-12; ++k)
      if (tr.valid[k]) p.observe(tr.time[k], tr.tracked.row(static_cast<Eigen::Index>(k)).transpose());
    predicted.row(i) = p.predict(tr.time[static_cast<size_t>(i)]).transpose();
  }
  return predicted;
}

void add_beating_metrics(const vision::StabilisationReport& st, double err, int valid, int frames,
                         std::map<std::string, double>& m) {
  m["beating.rms_mm"] = err;
  m["beating.residual_ratio"] = st.ratio;
  m["beating.raw_motion_rms_mm"] = st.raw_rms_mm;
  m["beating.residual_rms_mm"] = st.residual_rms_mm;
  m["beating.occluded_residual_rms_mm"] = st.occluded_rms_mm;
  m["beating.heart_hz"] = st.heart_hz;
  m["beating.respiration_hz"] = st.respiration_hz;
  m["beating.valid_fraction"] = valid / static_cast<double>(frames);
}

// Paper Fig. 11 (tracked against true) and the residual in the stabilised frame after warm-up.
void write_beating_charts(const std::filesystem::path& dir, const Track& tr,
                          const Eigen::MatrixX3d& predicted, const BeatPlan& plan, int frames, bool recorded,
                          std::ostream& md, Result& r) {
  constexpr const char* kName = "beating";
  const auto files =
      render::write_trajectory_charts(dir / "figure11", tr.time, tr.tracked, tr.truth, tr.valid,
                                      recorded ? "no truth (recorded frames)" : "true (twin)");
  for (const auto& f : files) {
    md << "![" << f.stem().string() << "](" << kName << "/" << f.filename().string() << ") ";
    r.files.push_back(f);
  }
  std::vector<render::Series> residual(1);
  residual[0].name = "|true - predicted| (mm)";
  for (int i = 0; i < frames; ++i)
    if (tr.time[static_cast<size_t>(i)] >= plan.warmup) {
      residual[0].x.push_back(tr.time[static_cast<size_t>(i)]);
      residual[0].y.push_back((predicted.row(i) - tr.truth.row(i)).norm());
    }
  const auto png = dir / "stabilised_residual.png";
  render::write_xy_chart(png, {"Residual motion in the stabilised frame", "time (s)", "residual (mm)"},
                         residual);
  md << "![residual](" << kName << "/" << png.filename().string() << ")\n";
  r.files.push_back(png);
}

}  // namespace

Result beating(const Options& o) {
  constexpr const char* kName = "beating";
  const HeartSetup h(o, kName);
  const auto& [scene, shape, rig, rectifier_ptr, texture, dir] = h;
  const bool recorded = !o.left.empty() || !o.stereo_video.empty();
  BeatPlan plan = beat_plan(o, scene, recorded);
  std::string motion_text;
  const auto state_at = beat_motion(o, shape, motion_text);
  progress(kName,
           std::to_string(plan.frames) + " frames at " + std::to_string(plan.fps) + " fps of " + motion_text);

  // The live predictor, fed with every valid track, re-seeds the tracker after the occlusion.
  vision::MotionPredictor live;
  const Track tr = recorded
                       ? follow_recorded(kName, o, rig, *rectifier_ptr)
                       : follow(
                             kName, rig, *rectifier_ptr, o, texture, state_at, plan.frames, plan.fps,
                             plan.occlude_from, plan.occlude_to, [&](double t) { return live.predict(t); },
                             [&](double t, const Eigen::Vector3d& p) { live.observe(t, p); });
  if (recorded) {  // no truth: tracking error is unknown; prediction is scored against the tracks
    plan.frames = static_cast<int>(tr.time.size());
    plan.warmup = std::min(plan.warmup, 0.5 * tr.time.back());
    motion_text = "recorded frames (" + std::to_string(plan.frames) + ")";
  }
  const int frames = plan.frames;
  const int valid = static_cast<int>(std::count(tr.valid.begin(), tr.valid.end(), 1));
  const double err = recorded ? kNaN : tracking_rms(tr);
  std::vector<bool> seen(tr.valid.begin(), tr.valid.end());
  const vision::StabilisationReport st =
      vision::evaluate_stabilisation(tr.time, tr.tracked, seen, tr.truth, 1.0 / plan.fps, plan.warmup);
  const Eigen::MatrixX3d predicted = predicted_one_frame_ahead(tr, frames, plan.fps);
  Result r;
  add_beating_metrics(st, err, valid, frames, r.metrics);
  write_track_csv(dir / "beating.csv", tr, &predicted);
  r.files.push_back(dir / "beating.csv");
  r.files.push_back(write_track_pvd(dir, "beating", tr));
  std::ostringstream md;
  md << "## Beating heart (paper Fig. 11) and motion prediction\n\n"
     << "The patch moves with " << motion_text << "; " << frames << " frames at " << plan.fps
     << " fps; an instrument hides the target from " << plan.occlude_from << " s to " << plan.occlude_to
     << " s and the tracker is re-seeded from the prediction.\n\n"
     << "- 3-D tracking RMS error: " << err << " mm (" << valid << "/" << frames << " frames valid)\n"
     << "- motion of the target: " << st.raw_rms_mm
     << " mm RMS; residual in the stabilised frame (prediction "
     << "one frame ahead, after " << plan.warmup << " s): " << st.residual_rms_mm << " mm RMS, " << st.ratio
     << "x smaller\n- over the occlusion the prediction is off by " << st.occluded_rms_mm << " mm RMS ("
     << st.occluded << " frames)\n- estimated heart rate " << st.heart_hz << " Hz, respiration "
     << st.respiration_hz << " Hz\n";
  if (o.charts) write_beating_charts(dir, tr, predicted, plan, frames, recorded, md, r);
  md << "\nTable: `" << kName << "/beating.csv` (tracked, true and predicted positions); ParaView series: `"
     << kName << "/beating.pvd`.\n\n";
  r.report = md.str();
  return r;
}

}  // namespace beatsim::app::experiments
