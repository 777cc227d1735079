// beatsim estimate: forces from tracked membrane nodes, the FEM's two estimators and Roark's.
#include <iomanip>
#include <iostream>

#include "apps/command.hpp"
#include "fem/estimation.hpp"
#include "fem/tracks.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"

namespace beatsim::app {
namespace {

struct EstimateArgs {
  SceneArgs scene;
  std::string tracks;
  std::string output;
  fem::EstimateOptions options;
};

void run(const EstimateArgs& args) {
  const mesh::Scene scene = mesh::load_scene(args.scene.scene, args.scene.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() + ": estimate needs a membrane scene");
  const fem::TrackTable tracks = fem::read_tracks(args.tracks);
  std::cerr << "estimate: meshing the scene, " << tracks.nodes.size() << " tracked nodes, "
            << tracks.frame_count() << " frames\n";
  const mesh::TetMesh mesh = mesh::make_mesh(scene);
  fem::MembraneEstimator est = [&] {
    try {
      return fem::MembraneEstimator(scene, mesh, tracks.nodes, args.options);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(args.tracks + ": " + e.what());
    }
  }();
  Eigen::MatrixX3d rest(static_cast<Eigen::Index>(tracks.nodes.size()), 3);
  for (std::size_t k = 0; k < tracks.nodes.size(); ++k)
    rest.row(static_cast<Eigen::Index>(k)) = mesh.nodes.row(tracks.nodes[k]);
  std::ofstream out(args.output);
  if (!out) throw std::invalid_argument("-o " + args.output + ": cannot write");
  out << std::setprecision(10)
      << "frame,force_fem_N,force_fem_regularised_N,force_roark_N,load_x_mm,load_y_mm\n";
  int flagged = 0;
  std::vector<std::uint8_t> valid;
  for (int f = 0; f < tracks.frame_count(); ++f) {
    const Eigen::MatrixX3d d = fem::track_displacements(tracks, f, rest, valid);
    const fem::EstimateRow r = est.frame(f, d, valid);
    if (!r.ok) {
      ++flagged;
      std::cerr << "estimate: frame " << f << " flagged (" << r.flag << "), last good values repeated\n";
    } else if (r.reanchored) {
      std::cerr << "estimate: frame " << f << " re-anchored: the jump persisted for "
                << args.options.vision.reanchor_frames << " consistent frames, accepted as the new state\n";
    }
    out << r.frame << "," << r.force_fem << "," << r.force_fem_regularised << "," << r.force_roark << ","
        << r.load.x() << "," << r.load.y() << "\n";
    if ((f + 1) % 30 == 0 || f + 1 == tracks.frame_count())
      std::cerr << "estimate: " << f + 1 << "/" << tracks.frame_count() << " frames\r" << std::flush;
  }
  std::cerr << "\nestimate: wrote " << args.output << " (" << flagged << " flagged frames)\n";
}

const Command command(40, [](CLI::App& root) {
  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "estimate",
      "Forces on the membrane from tracked node positions (tracks CSV frame,node,x,y,z,valid in world mm,\n"
      "node = node id of the scene's mesh, frame 0 = rest shape). Per frame, CSV\n"
      "frame,force_fem_N,force_fem_regularised_N,force_roark_N,load_x_mm,load_y_mm:\n"
      "  force_fem: tracked displacements prescribed, total reaction (N, along -z);\n"
      "  force_fem_regularised: Tikhonov-regularised nodal loads that best explain the tracks, and where\n"
      "    they sit (load_x/y); force_roark: paper eq. 4.2/4.1 at that point from the most deflected node.\n"
      "Frames with non-finite or jumping tracks are flagged on stderr and repeat the last good values.\n"
      "A jump (a node more than --max-jump from the last good frame) that persists is believed: after\n"
      "--reanchor-frames consecutive frames that agree with each other (each within --max-jump of the\n"
      "one before) the frame is accepted and becomes the new reference; a one-frame outlier stays flagged.\n"
      "Example: beatsim estimate --scene membrane --tracks tracks.csv -o forces.csv");
  add_scene_options(*cmd, args->scene);
  cmd->add_option("--tracks", args->tracks, "Tracks CSV (from beatsim track dots)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Output CSV")->required();
  cmd->add_option("--max-jump", args->options.vision.max_jump,
                  "Flag a frame when a node moves more than this (mm) "
                  "from the last good frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--reanchor-frames", args->options.vision.reanchor_frames,
                  "Accept a jump after this many consecutive consistent frames (1 = never flag jumps)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-displacement", args->options.vision.max_displacement,
                  "Flag a frame when a node is displaced more than this (mm)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--lambda", args->options.regularised.lambda,
                  "Relative Tikhonov weight of the regularised estimator")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--region", args->options.regularised.region_radius,
                  "Radius (mm) of the contact region whose nodal loads are fitted")
      ->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
