// `beatsim twin`: the digital twin writes stereo image sequences with exact ground truth.
#include "apps/experiments/twin_sequences.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "mesh/scene.hpp"
#include "vision/rig.hpp"
#include "vision/twin/camera.hpp"
#include "vision/twin/chessboard.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/plate.hpp"

namespace beatsim::app::experiments {
namespace {

namespace fs = std::filesystem;
using vision::PointTruth;

vision::StereoRig load_rig(const TwinSequence& a, const mesh::Scene& scene) {
  return vision::read_rig(a.rig.empty() ? scene.rig : fs::path(a.rig));
}

fs::path prepare_out(const TwinSequence& a, const vision::StereoRig& rig) {
  if (a.out.empty()) throw std::invalid_argument("-o: an output directory is required");
  const fs::path dir(a.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::invalid_argument("-o " + a.out + ": cannot create the directory");
  vision::write_rig(rig, dir / "rig.yaml");
  return dir;
}

void write_pair(const fs::path& dir, int frame, const vision::StereoImages& img) {
  char name[32];
  std::snprintf(name, sizeof name, "left_%04d.png", frame);
  if (!cv::imwrite((dir / name).string(), img.left))
    throw std::runtime_error("cannot write " + (dir / name).string());
  std::snprintf(name, sizeof name, "right_%04d.png", frame);
  if (!cv::imwrite((dir / name).string(), img.right))
    throw std::runtime_error("cannot write " + (dir / name).string());
}

// x,y,z,left_u,left_v,right_u,right_v,visible
void write_truth(std::ostream& out, const PointTruth& t) {
  out << t.world.x() << "," << t.world.y() << "," << t.world.z() << "," << t.left.x() << "," << t.left.y()
      << "," << t.right.x() << "," << t.right.y() << "," << (t.in_left && t.in_right ? 1 : 0) << "\n";
}

vision::Lighting frame_lighting(const TwinImaging& a, int frame) {
  return vision::jittered_lighting(a.jitter, a.seed * 7919 + static_cast<std::uint64_t>(frame));
}

void progress(const char* what, int done, int total) {
  std::cerr << "\rtwin " << what << ": frame " << done << "/" << total << std::flush;
  if (done == total) std::cerr << "\n";
}

}  // namespace

void twin_membrane(const TwinSequence& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene, a.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() + ": twin membrane needs a membrane scene");
  if (a.load.size() != 2) throw std::invalid_argument("--load: expected X,Y in mm");
  const vision::StereoRig rig = load_rig(a, scene);
  // The reference shape: the clamped thin plate under a point load (eq. 4.2), the twin's own.
  const vision::ClampedPlate plate{scene.material.E, scene.material.nu, scene.membrane.radius,
                                   scene.membrane.thickness};
  const Eigen::Vector2d load(a.load[0], a.load[1]);
  if (!(load.norm() < plate.radius))
    throw std::invalid_argument("--load: the load point must lie inside the disc");
  const std::vector<double> depths = a.depths;
  const int repeats = a.frames == 0 ? 1 : a.frames;
  if (repeats < 1 || repeats > 1000) throw std::invalid_argument("--frames: must lie in 1..1000");
  const fs::path dir = prepare_out(a, rig);
  const vision::TwinRenderer renderer(rig, a.im.imaging);
  std::ofstream truth(dir / "truth.csv");
  truth.precision(10);
  truth << "frame,deflection_mm,node,x,y,z,left_u,left_v,right_u,right_v,visible\n";
  const int total = static_cast<int>(depths.size()) * repeats;
  int frame = 0;
  for (double depth : depths)
    for (int r = 0; r < repeats; ++r, ++frame) {
      vision::TwinMembrane m;
      m.radius = scene.membrane.radius;
      m.dots = scene.membrane.dots;
      m.displacement = vision::point_load_field(plate, depth, load, a.in_plane);
      const vision::MembraneSurface surface(m);
      const vision::Lighting light = frame_lighting(a.im, frame);
      write_pair(dir, frame, renderer.render(surface, a.im.seed * 100003 + frame, light, light));
      const auto dots = surface.dot_positions();
      for (std::size_t k = 0; k < dots.size(); ++k) {
        truth << frame << "," << depth << "," << k << ",";
        write_truth(truth, vision::observe(rig, dots[k]));
      }
      progress("membrane", frame + 1, total);
    }
}

void twin_chessboard(const TwinSequence& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene, a.overrides);
  const vision::StereoRig rig = load_rig(a, scene);
  const int n = a.frames == 0 ? 20 : a.frames;
  vision::TwinChessboard board;
  board.square = a.square;
  const auto poses = vision::chessboard_poses(rig, board, n, a.im.seed, a.max_tilt);
  const fs::path dir = prepare_out(a, rig);
  const vision::TwinRenderer renderer(rig, a.im.imaging);
  std::ofstream pose_csv(dir / "poses.csv"), corner_csv(dir / "corners.csv");
  pose_csv.precision(12);
  corner_csv.precision(10);
  pose_csv << "frame,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz\n";
  corner_csv << "frame,corner,x,y,z,left_u,left_v,right_u,right_v,visible\n";
  // Frame n: the board lying in the membrane plane, centred on the origin (the world pair).
  vision::TwinChessboard flat = board;
  flat.t = -Eigen::Vector3d((board.cols - 1) * board.square / 2, (board.rows - 1) * board.square / 2, 0);
  std::vector<vision::TwinChessboard> all = poses;
  all.push_back(flat);
  for (int k = 0; k < static_cast<int>(all.size()); ++k) {
    const vision::ChessboardSurface surface(all[static_cast<std::size_t>(k)]);
    const vision::Lighting light = frame_lighting(a.im, k);
    write_pair(dir, k, renderer.render(surface, a.im.seed * 100003 + k, light, light));
    const auto& b = all[static_cast<std::size_t>(k)];
    pose_csv << k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pose_csv << "," << b.R(i, j);
    pose_csv << "," << b.t.x() << "," << b.t.y() << "," << b.t.z() << "\n";
    const auto corners = surface.corners();
    for (std::size_t c = 0; c < corners.size(); ++c) {
      corner_csv << k << "," << c << ",";
      write_truth(corner_csv, vision::observe(rig, corners[c]));
    }
    progress("chessboard", k + 1, static_cast<int>(all.size()));
  }
  std::cout << "wrote " << n << " calibration pairs (frames 0.." << n - 1 << ") and the world pair (frame "
            << n << ", board in the membrane plane) to " << dir.string() << "\n";
}

void twin_heart(const TwinSequence& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene, a.overrides);
  if (scene.kind != mesh::SceneKind::heart_patch)
    throw std::invalid_argument(scene.source.string() +
                                ": twin heart needs a heart_patch scene (--scene heart_patch)");
  if (a.motion != "trajectory" && a.motion != "beating")
    throw std::invalid_argument("--motion '" + a.motion + "': expected trajectory or beating");
  if (!(std::isfinite(a.rate) && a.rate > 0 && a.rate <= 1000))
    throw std::invalid_argument("--rate: must lie in (0, 1000] Hz");
  const vision::StereoRig rig = load_rig(a, scene);
  const vision::HeartPatchShape shape{scene.heart.length, scene.heart.width, scene.heart.dome_height};
  const auto texture = std::make_shared<const vision::HeartTexture>(shape, a.im.seed);
  const vision::PaperTrajectory traj{10.0, a.speed};
  const vision::BeatingMotion beat;
  const int n = a.frames == 0 ? 60 : a.frames;
  if (n < 1 || n > 100000) throw std::invalid_argument("--frames: must lie in 1..100000");
  // Tracked material points: the centre (on a vessel) and a grid at the scene's spacing, kept
  // 8 mm inside the patch outline so a 20 x 20 px window stays on the patch.
  std::vector<Eigen::Vector2d> points{Eigen::Vector2d::Zero()};
  const double sp = scene.heart.tracked_spacing, A = shape.length / 2 - 8, B = shape.width / 2 - 8;
  for (double y = -std::floor(B / sp) * sp; y <= B; y += sp)
    for (double x = -std::floor(A / sp) * sp; x <= A; x += sp)
      if ((x / A) * (x / A) + (y / B) * (y / B) <= 1 && (x != 0 || y != 0)) points.emplace_back(x, y);
  const fs::path dir = prepare_out(a, rig);
  const vision::TwinRenderer renderer(rig, a.im.imaging);
  std::ofstream truth(dir / "truth.csv");
  truth.precision(10);
  truth << "frame,time_s,point,u,v,x,y,z,left_u,left_v,right_u,right_v,visible\n";
  for (int k = 0; k < n; ++k) {
    const double t = k / a.rate;
    vision::HeartState state;
    if (a.motion == "trajectory")
      state.t = traj.position(t);
    else
      state = beat.state(shape, t);
    const vision::HeartSurface surface(texture, state);
    const vision::Lighting light = frame_lighting(a.im, k);
    write_pair(dir, k, renderer.render(surface, a.im.seed * 100003 + k, light, light));
    for (std::size_t p = 0; p < points.size(); ++p) {
      truth << k << "," << t << "," << p << "," << points[p].x() << "," << points[p].y() << ",";
      write_truth(truth, vision::observe(rig, surface.position(points[p])));
    }
    progress("heart", k + 1, n);
  }
  if (a.motion == "trajectory")
    std::cout << "paper trajectory at " << a.speed << " mm/s mean: one loop every " << traj.period() << " s ("
              << traj.period() * a.rate << " frames at " << a.rate << " Hz)\n";
}

void twin_rig(const TwinSequence& a) {
  if (a.out.empty()) throw std::invalid_argument("-o: an output rig file is required");
  const vision::StereoRig rig = vision::make_twin_rig(a.spec);
  vision::write_rig(rig, a.out);
  std::cout << "wrote " << a.out << ": f = " << rig.left.K(0, 0) << " px, baseline " << rig.baseline()
            << " mm, verge " << std::acos(rig.R(2, 2)) * 180 / 3.14159265358979323846 << " deg\n";
}

}  // namespace beatsim::app::experiments
