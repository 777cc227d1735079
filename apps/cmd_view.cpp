// beatsim view: the live VTK scene of a scene's surface, the stylus and the force.
// Until branch fem is merged the deformation is a stand-in (render/dent_model.hpp: a Gaussian dent
// under the stylus) and the force is the Roark oracle (fem/roark.hpp); the help says so.
#ifdef BEATSIM_WITH_VTK
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/command.hpp"
#include "fem/roark.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/dent_model.hpp"
#include "render/interactive_stylus.hpp"
#include "render/preview_mesh.hpp"
#include "render/session.hpp"
#include "render/viewer.hpp"
#include "render/vtk_io.hpp"

namespace beatsim::app {
namespace {
namespace fs = std::filesystem;

struct ViewArgs {
  SceneArgs scene;
  std::string colour_by = "displacement";
  bool offscreen = false;
  std::string screenshot, frames, record, vtk;
  double duration = 4.0;
  double fps = 30.0;
  double time = -1;
  double depth = 4.5;
  double safe_limit = 1.5;
  int width = 1024, height = 768;
  std::vector<int> cells;
};

// The plate the Roark oracle sees: the membrane itself, or for the heart patch a clamped disc
// of its half-width and thickness (a stand-in until the FEM is merged).
fem::Plate plate_of(const mesh::Scene& s) {
  if (s.kind == mesh::SceneKind::membrane)
    return {s.material.E, s.material.nu, s.membrane.radius, s.membrane.thickness};
  return {s.material.E, s.material.nu, std::min(s.heart.length, s.heart.width) / 2, s.heart.thickness};
}

// Force on the hand (N, +z out of the tissue) for a dent of the given depth at the contact point.
Eigen::Vector3d stand_in_force(const render::Dent& d, const fem::Plate& plate) {
  if (!d.contact_flag) return Eigen::Vector3d::Zero();
  const double p = std::min(d.contact.head<2>().norm(), 0.95 * plate.radius);
  return {0, 0, fem::roark_force_from_deflection(d.depth_mm, p, plate)};
}

// Rest positions of the tracked points: the membrane's fiducial dots, or the heart patch's
// tracked grid (tracked_spacing) inside 90 % of its ellipse, on the dome.
Eigen::MatrixX3d tracked_rest(const mesh::Scene& s) {
  std::vector<Eigen::Vector3d> pts;
  if (s.kind == mesh::SceneKind::membrane) {
    for (const auto& d : s.membrane.dots) pts.emplace_back(d.x(), d.y(), 0.0);
  } else {
    const double A = s.heart.length / 2, B = s.heart.width / 2, h = s.heart.tracked_spacing;
    for (double y = -std::floor(B / h) * h; y <= B; y += h)
      for (double x = -std::floor(A / h) * h; x <= A; x += h) {
        const double q = (x / A) * (x / A) + (y / B) * (y / B);
        if (q < 0.81) pts.emplace_back(x, y, s.heart.dome_height * (1 - q));
      }
  }
  Eigen::MatrixX3d m(static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return m;
}

// The dots moved by the dent; a dot within 4 mm (in plan) of the stylus is hidden from the
// cameras by the instrument and marked lost (a stand-in for the tracker's validity).
void move_dots(const render::DentModel& dent, const render::Dent& d, const Eigen::Vector3d& stylus,
               const Eigen::MatrixX3d& rest, Eigen::MatrixX3d& dots, std::vector<std::uint8_t>& valid) {
  dots = rest;
  valid.assign(static_cast<size_t>(rest.rows()), 1);
  for (Eigen::Index i = 0; i < rest.rows(); ++i) {
    const Eigen::Vector3d x = rest.row(i).transpose();
    dots(i, 2) -= dent.depth_at(x, d);
    if ((x.head<2>() - stylus.head<2>()).norm() < 4 && stylus.z() > dots(i, 2))
      valid[static_cast<size_t>(i)] = 0;
  }
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

void run(const ViewArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
  if (a.colour_by == "von-mises")
    throw std::invalid_argument(
        "--colour-by von-mises: needs the FEM stress (branch fem), not merged yet; use displacement");
  if (a.colour_by != "displacement")
    throw std::invalid_argument("--colour-by '" + a.colour_by + "': expected displacement or von-mises");
  if (!(a.fps > 0 && a.fps <= 1000)) throw std::invalid_argument("--fps must lie in (0, 1000]");
  if (!(a.duration > 0 && a.duration <= 3600))
    throw std::invalid_argument("--duration must lie in (0, 3600] s");
  if (!(a.safe_limit > 0)) throw std::invalid_argument("--safe-limit must be > 0 N");
  if (!(a.depth >= 0 && a.depth < 30)) throw std::invalid_argument("--depth must lie in [0, 30) mm");
  if (!a.cells.empty() && (a.cells.size() != 3 || *std::min_element(a.cells.begin(), a.cells.end()) < 1))
    throw std::invalid_argument("--cells: expected three counts NX NY NZ >= 1");
  if (!a.offscreen && (!a.screenshot.empty() || !a.frames.empty()))
    throw std::invalid_argument("--screenshot and --frames need --offscreen");

  const bool membrane = scene.kind == mesh::SceneKind::membrane;
  // The scene's TetGen mesh, or with --cells the structured preview mesh (render/preview_mesh.hpp).
  const mesh::TetMesh m = a.cells.empty() ? mesh::make_mesh(scene)
                                          : render::preview_mesh(scene, a.cells[0], a.cells[1], a.cells[2]);
  const render::Surface surface = render::boundary_surface(m);
  const render::DentModel dent(surface, render::DentModel::vertices_of(surface, m.node_sets.at("top")),
                               membrane ? 8.0 : 10.0);
  const fem::Plate plate = plate_of(scene);
  const double top_z = dent.probe({0, 0, 1e3}).contact.z();
  std::cerr << "view: " << scene.name << (a.cells.empty() ? ", mesh " : ", preview mesh ") << m.tet_count()
            << " tets, surface " << surface.vertices.rows() << " vertices, " << surface.triangles.rows()
            << " triangles\n";

  render::ViewerOptions opt;
  opt.offscreen = a.offscreen;
  opt.width = a.width;
  opt.height = a.height;
  opt.safe_force_N = a.safe_limit;
  opt.scalar_lo = 0;
  opt.scalar_hi = a.offscreen ? std::max(a.depth, 0.5) : 5.0;  // fixed colours across a movie
  opt.title = "beatsim view: " + scene.name;
  render::Viewer viewer(surface, opt);
  const std::map<std::string, std::string> meta{{"scene", scene.name},
                                                {"safe_force_N", std::to_string(a.safe_limit)},
                                                {"deformation", "stand-in Gaussian dent (FEM not merged)"},
                                                {"force_model", "Roark oracle"}};
  Eigen::MatrixX3d positions;
  Eigen::VectorXd magnitude;
  const Eigen::MatrixX3d dots_rest = tracked_rest(scene);
  Eigen::MatrixX3d dots;
  std::vector<std::uint8_t> valid;

  if (a.offscreen) {
    // Scripted press: one press over the duration; haptic samples at 1 kHz, frames at --fps.
    std::optional<render::SessionRecorder> rec;
    if (!a.record.empty()) rec.emplace(a.record, surface, meta);
    std::optional<render::PvdSeries> volume;
    render::Surface volume_nodes;  // the dent applied to every mesh node, for the .vtu series
    std::optional<render::DentModel> volume_dent;
    if (!a.vtk.empty()) {
      volume.emplace(fs::path(a.vtk) / "volume.pvd");
      volume_nodes.vertices = m.nodes;
      volume_dent.emplace(volume_nodes, m.node_sets.at("top"), membrane ? 8.0 : 10.0);  // vertex = node
    }
    const double shot_time = a.time >= 0 ? a.time : a.duration / 2;
    const bool only_shot = a.frames.empty() && a.record.empty() && a.vtk.empty();
    const int nframes = only_shot ? 1 : static_cast<int>(std::floor(a.duration * a.fps)) + 1;
    bool shot_done = a.screenshot.empty();
    bool warned = false;
    double next_sample = 0;
    for (int f = 0; f < nframes; ++f) {
      const double t = only_shot ? shot_time : f / a.fps;
      for (; rec && next_sample <= t + 1e-12; next_sample += 1e-3) {
        const Eigen::Vector3d p = render::scripted_stylus(next_sample, a.duration, top_z, a.depth);
        const render::Dent d = dent.probe(p);
        rec->add_sample({next_sample, p, d.contact_flag ? d.contact - Eigen::Vector3d(0, 0, d.depth_mm) : p,
                         stand_in_force(d, plate), d.contact_flag});
      }
      const Eigen::Vector3d p = render::scripted_stylus(t, a.duration, top_z, a.depth);
      const render::Dent d = dent.apply(p, positions, magnitude);
      const Eigen::Vector3d force = stand_in_force(d, plate);
      move_dots(dent, d, p, dots_rest, dots, valid);
      viewer.set_surface(positions, magnitude);
      viewer.set_dots(dots, valid);
      viewer.set_tool({true, p, d.contact_flag ? d.contact - Eigen::Vector3d(0, 0, d.depth_mm) : p, force,
                       d.contact_flag});
      // No vision, FEM or haptic loop runs in a scripted off-screen press: their rates show "-".
      viewer.set_hud({std::nan(""), std::nan(""), std::nan(""),
                      "t " + std::to_string(t).substr(0, 5) + " s | scripted | stand-in dent, Roark force"});
      if (rec) {
        rec->add_surface(t, positions);
        rec->add_dots(t, dots, valid);
      }
      if (volume) {
        Eigen::MatrixX3d vp;
        Eigen::VectorXd vm;
        volume_dent->apply(p, vp, vm);
        render::VolumeFields fields;
        fields.displacement = vp - m.nodes;
        char name[40];
        std::snprintf(name, sizeof name, "volume/frame_%06d.vtu", f);
        render::write_vtu(fs::path(a.vtk) / name, m, fields);
        volume->add(t, name);
      }
      if (!a.frames.empty() || (!shot_done && t >= shot_time - 1e-9)) viewer.render();
      if (!a.frames.empty()) viewer.save_frame(a.frames, f);
      if (!shot_done && t >= shot_time - 1e-9) {
        viewer.screenshot(a.screenshot);
        shot_done = true;
      }
      if (viewer.force_warning() && !warned)
        std::cerr << "view: WARNING t = " << t << " s: force " << force.norm() << " N above the safe limit "
                  << a.safe_limit << " N\n";
      warned = viewer.force_warning();
      if (nframes > 1 && f % 30 == 0)
        std::cerr << "view: frame " << f << "/" << nframes << "\r" << std::flush;
    }
    if (!shot_done) {
      viewer.render();
      viewer.screenshot(a.screenshot);
    }
    if (rec) rec->close();
    if (volume) volume->flush();
    if (nframes > 1) std::cerr << "\n";
    if (!a.screenshot.empty()) std::cout << "screenshot " << a.screenshot << "\n";
    if (!a.frames.empty()) std::cout << "frames " << a.frames << "/frame_*.png (" << nframes << ")\n";
    if (rec) std::cout << "session " << a.record << "\n";
    if (volume) std::cout << "vtk " << (fs::path(a.vtk) / "volume.pvd").string() << "\n";
    return;
  }

  // Interactive: the keyboard/mouse stylus drives the dent; v starts and stops recording.
  render::InteractiveStylus stylus({0, 0, top_z + 10}, 0.5, {plate.radius + 10, plate.radius + 10, 40});
  std::optional<render::SessionRecorder> rec;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  double fps = std::nan("");
  int recorded = 0;
  auto tick = [&]() {
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (dt > 0) fps = std::isnan(fps) ? 1 / dt : 0.9 * fps + 0.1 / dt;
    const render::StylusToggles tg = stylus.toggles();
    if (tg.paused) return true;
    const Eigen::Vector3d p = stylus.position();
    const render::Dent d = dent.apply(p, positions, magnitude);
    const Eigen::Vector3d force = stand_in_force(d, plate);
    const Eigen::Vector3d proxy = d.contact_flag ? d.contact - Eigen::Vector3d(0, 0, d.depth_mm) : p;
    move_dots(dent, d, p, dots_rest, dots, valid);
    viewer.set_surface(positions, magnitude);
    viewer.set_dots(dots, valid);
    viewer.set_tool({true, p, proxy, force, d.contact_flag});
    std::string status = std::string(tg.robust_collision ? "robust" : "paper") + " collision (stand-in) | " +
                         (tg.fem_force ? "FEM force (not merged: Roark)" : "Roark force");
    if (tg.recording && !rec) {
      const std::string dir = a.record.empty() ? "session-" + timestamp() : a.record;
      rec.emplace(dir, surface, meta);
      std::cerr << "view: recording to " << dir << "\n";
    } else if (!tg.recording && rec) {
      rec->close();
      std::cerr << "view: recorded " << recorded << " frames to " << rec->dir() << "\n";
      rec.reset();
    }
    if (rec) {
      const double t = std::chrono::duration<double>(now - start).count();
      rec->add_sample({t, p, proxy, force, d.contact_flag});
      rec->add_surface(t, positions);
      rec->add_dots(t, dots, valid);
      ++recorded;
      status += " | REC";
    }
    viewer.set_hud({fps, std::nan(""), std::nan(""), status});
    return true;
  };
  std::cerr << "view: " << render::InteractiveStylus::help() << "\n";
  viewer.run(
      &stylus, tick, [](const std::string&, render::SessionKey) {}, 1.0 / a.fps);
  if (rec) rec->close();
}

const Command command(60, [](CLI::App& root) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = root.add_subcommand(
      "view",
      "Live VTK view of a scene's tissue surface with the stylus, its proxy and the force.\n"
      "The surface is updated in place every frame, coloured by displacement magnitude (mm) with a\n"
      "scalar bar; the force (N) is an arrow; the heads-up line shows rates and the force, and a\n"
      "warning appears above --safe-limit. Interactive: arrows, a/z and Ctrl+drag move the stylus;\n"
      "space pause, r reset, c collision, f force model, v record a session, q quit.\n"
      "The mesh is the scene's (mesh::make_mesh; --cells: a structured preview mesh). STAND-IN until\n"
      "the FEM is wired in: a Gaussian dent under the stylus and the Roark force (heart patch: a\n"
      "clamped disc of its half-width);\n"
      "dots (white; red = lost) are the scene's dots moved by the dent, lost under the stylus.\n"
      "Off screen (under xvfb-run) a scripted press runs for --duration: --screenshot, PNG --frames\n"
      "for movies, --record a session (1 kHz samples), --vtk a .vtu/.pvd volume series.\n"
      "Example: xvfb-run -a beatsim view --scene membrane --offscreen --screenshot view.png");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("--colour-by", args->colour_by, "displacement (|u|, mm) or von-mises (MPa, needs the FEM)")
      ->capture_default_str();
  cmd->add_flag("--offscreen", args->offscreen, "Render without a window (scripted stylus)");
  cmd->add_option("--screenshot", args->screenshot, "PNG of the frame at --time (off screen)");
  cmd->add_option("--frames", args->frames, "Directory for a PNG sequence frame_000000.png ... (off screen)");
  cmd->add_option("--record", args->record, "Session directory to record (see beatsim replay/report)");
  cmd->add_option("--vtk", args->vtk,
                  "Directory for volume.pvd + .vtu frames with displacement (off screen)");
  cmd->add_option("--duration", args->duration, "Scripted press duration, s")->capture_default_str();
  cmd->add_option("--fps", args->fps, "Frames per second (off screen: frame times; on screen: refresh)")
      ->capture_default_str();
  cmd->add_option("--time", args->time, "Time of the --screenshot, s (default: mid press, the deepest)");
  cmd->add_option("--depth", args->depth, "Scripted maximum indentation, mm")->capture_default_str();
  cmd->add_option("--safe-limit", args->safe_limit, "Safe force on tissue, N (warning above)")
      ->capture_default_str();
  cmd->add_option("--width", args->width, "Window width, pixels")->capture_default_str();
  cmd->add_option("--height", args->height, "Window height, pixels")->capture_default_str();
  cmd->add_option("--cells", args->cells,
                  "Use a structured preview mesh of NX NY NZ cells (6 tets each) instead of TetGen's")
      ->expected(3);
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
