// beatsim twin: the digital twin writes stereo image sequences with exact ground truth
// (vision/twin*.hpp), so the whole pipeline runs with no hardware.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.hpp"
#include "mesh/scene.hpp"
#include "vision/rig.hpp"
#include "vision/twin/camera.hpp"
#include "vision/twin/chessboard.hpp"
#include "vision/twin/heart.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/plate.hpp"
#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::app {
namespace {

namespace fs = std::filesystem;
using vision::PointTruth;

struct ImagingArgs {
  vision::Imaging imaging;
  double jitter = 0.03;
  std::uint64_t seed = 1;
};

struct TwinArgs {
  SceneArgs scene;
  std::string rig;  // empty: the scene's rig
  std::string out;
  int frames = 0;  // 0: the command's default
  ImagingArgs im;
  // membrane
  std::string deflection = "0:0.5:5";
  std::vector<double> load{0, 0};
  bool in_plane = true;
  // chessboard
  double square = 10;
  double max_tilt = 35;
  // heart
  std::string motion = "trajectory";
  double speed = 50, rate = 30;
  // rig
  vision::TwinRigSpec spec;
};

void add_imaging_options(CLI::App& cmd, ImagingArgs& a) {
  cmd.add_option("--supersample", a.imaging.supersample, "Samples per pixel side (anti-aliasing), 1..8")
      ->capture_default_str();
  cmd.add_option("--noise", a.imaging.noise_sigma, "Sensor noise sigma, grey levels of 255")
      ->capture_default_str();
  cmd.add_option("--blur", a.imaging.blur_sigma, "Optical blur sigma, px")->capture_default_str();
  cmd.add_option("--lighting-jitter", a.jitter,
                 "Per-frame lighting change: gain 1 +- J, offset +- 100 J, gradients +- 200 J grey levels")
      ->capture_default_str();
  cmd.add_option("--seed", a.seed, "Seed of noise and lighting (reproducible sequences)")
      ->capture_default_str();
}

vision::StereoRig load_rig(const TwinArgs& a, const mesh::Scene& scene) {
  return vision::read_rig(a.rig.empty() ? scene.rig : fs::path(a.rig));
}

fs::path prepare_out(const TwinArgs& a, const vision::StereoRig& rig) {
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

vision::Lighting frame_lighting(const ImagingArgs& a, int frame) {
  return vision::jittered_lighting(a.jitter, a.seed * 7919 + static_cast<std::uint64_t>(frame));
}

void progress(const char* what, int done, int total) {
  std::cerr << "\rtwin " << what << ": frame " << done << "/" << total << std::flush;
  if (done == total) std::cerr << "\n";
}

void run_membrane(const TwinArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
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
  const std::vector<double> depths = parse_range(a.deflection, "--deflection");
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

void run_chessboard(const TwinArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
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

void run_heart(const TwinArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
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

void run_rig(const TwinArgs& a) {
  if (a.out.empty()) throw std::invalid_argument("-o: an output rig file is required");
  const vision::StereoRig rig = vision::make_twin_rig(a.spec);
  vision::write_rig(rig, a.out);
  std::cout << "wrote " << a.out << ": f = " << rig.left.K(0, 0) << " px, baseline " << rig.baseline()
            << " mm, verge " << std::acos(rig.R(2, 2)) * 180 / 3.14159265358979323846 << " deg\n";
}

const char* kCsvHelp =
    " then x,y,z,left_u,left_v,right_u,right_v,visible:\nworld mm (membrane rest plane z = 0, centre at the "
    "origin, z towards the cameras), pixels of the\noriginal unrectified images (pixel centres at integers), "
    "visible = seen inside both images.";

const Command command(60, [](CLI::App& root) {
  CLI::App* twin = root.add_subcommand(
      "twin",
      "The digital twin: renders stereo image sequences with exact ground truth by ray casting\n"
      "through the distorted pinhole model (anti-aliasing, blur, sensor noise, lighting changes).\n"
      "Writes DIR/left_%04d.png, DIR/right_%04d.png (from 0), DIR/rig.yaml and ground-truth CSVs.\n"
      "Example: beatsim twin membrane -o out/membrane --deflection 0:0.5:5");
  twin->require_subcommand(1);

  auto common = [](CLI::App& cmd, TwinArgs& args, const std::string& scene) {
    args.scene.scene = scene;
    add_scene_options(cmd, args.scene);
    cmd.add_option("--rig", args.rig, "Rig YAML file (default: the scene's rig, assets/rigs/default.yaml)");
    cmd.add_option("-o,--out", args.out, "Output directory")->required();
    add_imaging_options(cmd, args.im);
  };

  // One sub-command: its own arguments (shared with its callback), the scene options when it
  // renders a scene, and the run function.
  auto sub = [&](const char* name, const std::string& help, const char* scene, void (*run)(const TwinArgs&)) {
    auto args = std::make_shared<TwinArgs>();
    CLI::App* cmd = twin->add_subcommand(name, help);
    if (scene) common(*cmd, *args, scene);
    cmd->callback([args, run] { run(*args); });
    return std::pair{cmd, args.get()};
  };

  {
    auto [cmd, args] = sub(
        "membrane",
        std::string("The dotted membrane pushed away from the cameras by a point load, one frame per\n"
                    "deflection of the load point (mm). Reference shape: the clamped thin plate (Roark,\n"
                    "eq. 4.2), independent of the FEM estimator; the top face also slides by (t/2) grad w.\n"
                    "truth.csv: frame,deflection_mm,node (scene dot id)") +
            kCsvHelp + "\nExample: beatsim twin membrane -o out/m --deflection 0:0.5:5 --load 15,0",
        "membrane", run_membrane);
    cmd->add_option("--deflection", args->deflection, "Load-point deflections START:STEP:STOP, mm")
        ->capture_default_str();
    cmd->add_option("--load", args->load, "Load point X,Y in mm (in the disc)")->delimiter(',')->expected(2);
    cmd->add_option("--frames", args->frames,
                    "Frames per deflection (fresh noise and lighting each), default 1");
    cmd->add_flag("!--no-in-plane", args->in_plane, "Out-of-plane reference field only");
  }
  {
    auto [cmd, args] =
        sub("chessboard",
            std::string("A 9x6 chessboard (inner corners) at random poses that both cameras see whole, for\n"
                        "`beatsim calibrate`; the last frame shows the board flat in the membrane plane,\n"
                        "centred on the origin (for --world). poses.csv: frame, R (row-major, world from\n"
                        "board; corner (i,j) at (i*square, j*square, 0)), t (mm). corners.csv: frame,corner "
                        "(row-major)") +
                kCsvHelp + "\nExample: beatsim twin chessboard -o out/calib --frames 20 --square 10",
            "membrane", run_chessboard);
    cmd->add_option("--frames", args->frames, "Board poses, default 20");
    cmd->add_option("--square", args->square, "Square size, mm")->capture_default_str();
    cmd->add_option("--max-tilt", args->max_tilt, "Largest board tilt about its axes, degrees")
        ->capture_default_str();
  }
  {
    auto [cmd, args] = sub(
        "heart",
        std::string("The textured foam heart patch (vessel-like dark curves), moved on the paper's\n"
                    "trajectory x = 10 cos th, y = 10 sin th, z = 10 (cos th + sin th) mm at --speed\n"
                    "(mean mm/s), or beating (1.2 Hz with harmonics, respiration 0.25 Hz, patch bulging).\n"
                    "truth.csv: frame,time_s,point,u,v (material point on the patch, mm; point 0 is the\n"
                    "centre, on a vessel)") +
            kCsvHelp + "\nExample: beatsim twin heart -o out/heart --frames 60 --motion trajectory",
        "heart_patch", run_heart);
    cmd->add_option("--frames", args->frames, "Frames, default 60");
    cmd->add_option("--motion", args->motion, "trajectory or beating")->capture_default_str();
    cmd->add_option("--speed", args->speed, "Mean speed along the paper's trajectory, mm/s")
        ->capture_default_str();
    cmd->add_option("--rate", args->rate, "Camera frame rate, Hz")->capture_default_str();
  }
  {
    auto [cmd, args] =
        sub("rig",
            "Writes the twin's default stereo rig, derived from an 8 mm lens on a 1/3\" sensor (640 x 480),\n"
            "two cameras verged on the membrane centre, with small lens tolerances and distortion.\n"
            "The file assets/rigs/default.yaml is this command's output.\n"
            "Example: beatsim twin rig -o assets/rigs/default.yaml --baseline 100 --distance 250",
            nullptr, run_rig);
    cmd->add_option("-o,--out", args->out, "Output rig YAML file")->required();
    cmd->add_option("--distance", args->spec.distance, "Rig midpoint to membrane centre, mm")
        ->capture_default_str();
    cmd->add_option("--baseline", args->spec.baseline, "Camera separation, mm")->capture_default_str();
    cmd->add_option("--elevation", args->spec.elevation_deg, "Tilt of the rig about world x, degrees")
        ->capture_default_str();
    cmd->add_option("--focal-mm", args->spec.lens_focal_mm, "Lens focal length, mm")->capture_default_str();
  }
});

}  // namespace
}  // namespace beatsim::app
