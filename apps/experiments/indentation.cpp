// Experiment 5.1: force from vision on the membrane. The twin's robot pushes a rigid flat tip
// into the membrane, 0-5 mm in 0.5 mm steps; a finer reference FEM mesh (an independent
// discretisation, DESIGN.md) gives the true shape, which the twin renders, and the "force sensor"
// reading (ATI Gamma noise and resolution); vision tracks the 31 dots; the estimator FEM (both
// estimators) and Roark turn the tracked displacements into forces.
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "apps/experiments/experiments.hpp"
#include "fem/force_estimator.hpp"
#include "fem/model.hpp"
#include "fem/roark.hpp"
#include "fem/surface.hpp"
#include "fem/top_face_grid.hpp"
#include "fem/vision_driven.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/membrane.hpp"
#include "mesh/scene.hpp"
#include "render/charts.hpp"
#include "render/vtk_io.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/sequence.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"

namespace beatsim::app::experiments {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr const char* kName = "indentation";

// ATI Gamma SI-65-5: Fz resolution 1/80 N; noise of about half a count.
double sensor_reading(double force, std::mt19937& rng) {
  constexpr double resolution = 1.0 / 80.0;
  std::normal_distribution<double> noise(0.0, 0.5 * resolution);
  return std::round((force + noise(rng)) / resolution) * resolution;
}

struct LoadCase {
  std::string name;
  Eigen::Vector2d centre;
};

struct Row {
  double robot = 0, vision = kNaN, truth = kNaN, sensor = 0, fem = kNaN, fem_reg = kNaN, roark = kNaN;
  Eigen::Vector2d located = Eigen::Vector2d::Constant(kNaN);
  int valid = 0;
  double dot_rms = kNaN, disp_rms = kNaN;  // twin only: 3-D error of dots, and of their displacements
};

// Reads "frame,<column>" CSVs of recorded runs (robot deflection, sensor force).
std::vector<double> read_column_csv(const std::string& file, const std::string& column) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot read");
  std::string line;
  std::getline(in, line);
  if (line != "frame," + column)
    throw std::invalid_argument(file + ": expected the header 'frame," + column + "', got '" + line + "'");
  std::vector<double> values;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto comma = line.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument("no comma");
      if (std::stoi(line.substr(0, comma)) != static_cast<int>(values.size()))
        throw std::invalid_argument("frame out of order");
      values.push_back(std::stod(line.substr(comma + 1)));
    } catch (const std::logic_error&) {
      throw std::invalid_argument(file + ": line " + std::to_string(n) +
                                  ": expected 'frame,value' with frames 0, 1, ...");
    }
    if (!std::isfinite(values.back()))
      throw std::invalid_argument(file + ": line " + std::to_string(n) + ": not finite");
  }
  return values;
}

}  // namespace

Result indentation(const Options& o) {
  const mesh::Scene scene = mesh::load_scene(o.scene.empty() ? "membrane" : o.scene, o.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() +
                                ": the indentation experiment needs a membrane scene");
  const bool recorded = !o.left.empty();
  const vision::StereoRig rig = vision::read_rig(recorded && !o.rig.empty() ? o.rig : scene.rig.string());
  const auto& g = scene.membrane;
  const fem::Plate plate{scene.material.E, scene.material.nu, g.radius, g.thickness};
  const std::filesystem::path dir = o.out / kName;
  std::filesystem::create_directories(dir);
  Result result;

  // The estimator: the scene's own mesh, dots tracked, rim clamped.
  progress(kName, "meshing and factorising the estimator model");
  const mesh::TetMesh est = mesh::make_mesh(scene);
  const std::vector<int>& dot_nodes = est.set("dots");
  const std::vector<int>& clamp = est.set("clamp");
  const fem::FemModel clamped(est, scene.material, fem::Constraints().clamp(clamp));
  std::vector<int> candidates;
  for (int n : est.set("top"))
    if (est.nodes.row(n).head<2>().norm() < g.radius - 1.0) candidates.push_back(n);
  const fem::ForceEstimator estimator(clamped, dot_nodes, candidates);
  Eigen::MatrixX2d dots_xy(static_cast<Eigen::Index>(g.dots.size()), 2);
  for (size_t k = 0; k < g.dots.size(); ++k)
    dots_xy.row(static_cast<Eigen::Index>(k)) = g.dots[k].transpose();

  const vision::Rectifier rectifier(rig);
  std::vector<LoadCase> cases{{"centre", {0, 0}}};
  if (!recorded) {
    cases.push_back({"between_dots", {7.5, 5.0}});
    if (!o.quick) cases.insert(cases.begin() + 1, LoadCase{"at_dot", {15.0, 0.0}});
  }
  const double step = o.quick ? 1.0 : 0.5;
  std::mt19937 rng(o.seed);
  std::ostringstream md;
  md << "## Experiment 5.1: force from vision on the membrane\n\n"
     << "Membrane E = " << scene.material.E << " MPa, nu = " << scene.material.nu << ", a = " << g.radius
     << " mm, t = " << g.thickness << " mm; " << g.dots.size() << " dots; estimator mesh " << est.node_count()
     << " nodes, " << est.tet_count() << " tets (order " << est.order() << ").\n\n";

  std::ofstream csv(dir / "indentation.csv");
  csv << "load_case,load_x_mm,load_y_mm,step,robot_deflection_mm,vision_deflection_mm,true_deflection_mm,"
         "force_sensor_N,force_fem_N,force_fem_regularised_N,force_roark_N,located_x_mm,located_y_mm,dots_"
         "valid,"
         "dot_position_rms_mm,dot_displacement_rms_mm\n";
  csv.precision(8);

  for (const LoadCase& lc : cases) {
    // The truth: a finer mesh with the tip circle at the load, indented by a bonded rigid tip.
    std::unique_ptr<fem::TopFaceGrid> truth_field;
    double k_ref = 0;
    std::vector<double> robot_steps, sensor_steps;
    std::unique_ptr<vision::StereoSequence> frames;
    if (recorded) {
      frames = std::make_unique<vision::StereoSequence>(vision::StereoSequence::pair(o.left, o.right));
      if (!o.robot_csv.empty()) robot_steps = read_column_csv(o.robot_csv, "deflection_mm");
      if (!o.sensor_csv.empty()) sensor_steps = read_column_csv(o.sensor_csv, "force_N");
    } else {
      progress(kName, "load " + lc.name + ": reference model (finer mesh, rigid tip)");
      mesh::Scene fine = scene;
      fine.mesh.refine += 1;
      const mesh::TetMesh ref = mesh::make_membrane_mesh(fine, {lc.centre});
      const std::vector<int>& tip = ref.set("tip0");
      fem::Constraints bc;
      bc.clamp(ref.set("clamp"));
      for (int n : tip) bc.prescribe(n, {0, 0, -1});
      const fem::FemModel ref_model(ref, scene.material, bc);
      fem::FemState st = ref_model.make_state();
      ref_model.solve(bc, st);
      for (int n : tip) k_ref -= st.reaction(3 * n + 2);
      truth_field = std::make_unique<fem::TopFaceGrid>(ref, st.u, g.radius + 0.5, 0.1);
      for (double d = 0; d <= 5.0 + 1e-9; d += step) robot_steps.push_back(d);
    }

    // The membrane's dots are dark on light rubber, about 130 px^2 at 250 mm with the default rig.
    vision::DotTrackerParams dot_params;
    dot_params.track.blob.polarity = vision::Polarity::dark;
    dot_params.track.blob.max_area = 400;
    vision::DotTracker tracker(rectifier, g.dots, dot_params);
    // A fresh solver per load case: each run starts at rest (the jump guard follows one run).
    fem::VisionDrivenSolver driven(est, scene.material, clamp, dot_nodes);
    vision::Imaging imaging;
    imaging.supersample = o.supersample;
    std::unique_ptr<vision::TwinRenderer> renderer;
    if (!recorded) renderer = std::make_unique<vision::TwinRenderer>(rig, imaging);
    render::PvdSeries pvd(dir / ("indentation_" + lc.name + ".pvd"));
    Eigen::MatrixX3d rest;
    std::vector<Row> rows;
    cv::Mat left, right;
    const int centre_dot = [&] {
      int best = 0;
      for (size_t k = 0; k < g.dots.size(); ++k)
        if ((g.dots[k] - lc.centre).norm() < (g.dots[static_cast<size_t>(best)] - lc.centre).norm())
          best = static_cast<int>(k);
      return best;
    }();
    const bool dot_under_tip =
        (g.dots[static_cast<size_t>(centre_dot)] - lc.centre).norm() < scene.mesh.indenter_radius;

    for (int i = 0;; ++i) {
      Row row;
      std::vector<Eigen::Vector3d> truth_dots;
      if (recorded) {
        if (!frames->next(left, right)) break;
        row.robot = i < static_cast<int>(robot_steps.size()) ? robot_steps[static_cast<size_t>(i)] : kNaN;
        row.sensor = i < static_cast<int>(sensor_steps.size()) ? sensor_steps[static_cast<size_t>(i)] : kNaN;
      } else {
        if (i >= static_cast<int>(robot_steps.size())) break;
        row.robot = robot_steps[static_cast<size_t>(i)];
        const double delta = row.robot;
        const fem::TopFaceGrid* field = truth_field.get();
        vision::TwinMembrane m;
        m.radius = g.radius;
        m.dots = g.dots;
        m.displacement = [field, delta](double x, double y) {
          return Eigen::Vector3d(delta * (*field)(x, y));
        };
        const vision::MembraneSurface surface(m);
        truth_dots = surface.dot_positions();
        const auto seed = static_cast<std::uint64_t>(o.seed) * 1000 + static_cast<std::uint64_t>(i);
        const auto images = renderer->render(surface, seed, vision::jittered_lighting(0.05, seed),
                                             vision::jittered_lighting(0.05, seed + 500));
        left = images.left;
        right = images.right;
        row.sensor = sensor_reading(k_ref * delta, rng);
      }
      const vision::TrackedNodes& t = tracker.track(left, right);
      const Eigen::Index n = static_cast<Eigen::Index>(t.points.size());
      if (i == 0) {
        rest.resize(n, 3);
        for (Eigen::Index k = 0; k < n; ++k) rest.row(k) = t.points[static_cast<size_t>(k)].world.transpose();
      }
      Eigen::MatrixX3d d(n, 3);
      std::vector<std::uint8_t> valid(static_cast<size_t>(n));
      std::vector<double> pos_err, disp_err;
      for (Eigen::Index k = 0; k < n; ++k) {
        const auto& p = t.points[static_cast<size_t>(k)];
        valid[static_cast<size_t>(k)] = p.valid && t.points.size() == g.dots.size();
        d.row(k) = (p.world - rest.row(k).transpose()).transpose();
        row.valid += valid[static_cast<size_t>(k)];
        if (!truth_dots.empty() && p.valid) {
          const Eigen::Vector3d truth_rest(g.dots[static_cast<size_t>(k)].x(),
                                           g.dots[static_cast<size_t>(k)].y(), 0);
          pos_err.push_back((p.world - truth_dots[static_cast<size_t>(k)]).norm());
          disp_err.push_back(
              (d.row(k).transpose() - (truth_dots[static_cast<size_t>(k)] - truth_rest)).norm());
        }
      }
      if (!pos_err.empty()) row.dot_rms = rms(pos_err), row.disp_rms = rms(disp_err);
      if (valid[static_cast<size_t>(centre_dot)]) row.vision = -d(centre_dot, 2);
      if (!truth_dots.empty()) row.truth = -truth_dots[static_cast<size_t>(centre_dot)].z();

      const fem::VisionFrame& f = driven.frame(d, valid);
      if (f.ok) row.fem = -f.total_force.z();
      const fem::ForceEstimate e = estimator.estimate(d, valid);
      if (e.ok) {
        row.fem_reg = e.force;
        row.located = e.location;
        row.roark = fem::roark_force_from_tracks(dots_xy, d, valid, e.location, plate);
      }
      rows.push_back(row);

      const std::string vtu = "indentation_" + lc.name + "_" + std::to_string(i) + ".vtu";
      render::VolumeFields fields;
      fields.displacement = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
          driven.state().u.data(), est.node_count(), 3);
      render::write_vtu(dir / vtu, est, fields);
      pvd.add(static_cast<double>(i), vtu);  // the robot holds each step for 1 s
      progress(kName, "load " + lc.name + ": step " + std::to_string(i) + " robot " +
                          std::to_string(row.robot) + " mm, vision " + std::to_string(row.vision) +
                          " mm, sensor " + std::to_string(row.sensor) + " N, FEM " + std::to_string(row.fem) +
                          " N, regularised " + std::to_string(row.fem_reg) + " N, Roark " +
                          std::to_string(row.roark) + " N");
      csv << lc.name << "," << lc.centre.x() << "," << lc.centre.y() << "," << i << "," << row.robot << ","
          << row.vision << "," << row.truth << "," << row.sensor << "," << row.fem << "," << row.fem_reg
          << "," << row.roark << "," << row.located.x() << "," << row.located.y() << "," << row.valid << ","
          << row.dot_rms << "," << row.disp_rms << "\n";
    }
    pvd.flush();
    result.files.push_back(pvd.file());

    // Errors: centre displacement against the robot over every step (dot under the tip only);
    // forces relative to the sensor over the 1-5 mm steps.
    std::vector<double> disp_err, fem_rel, reg_rel, roark_rel, dot_rms, disp_rms;
    for (const Row& r : rows) {
      if (dot_under_tip && std::isfinite(r.vision) && std::isfinite(r.robot))
        disp_err.push_back(r.vision - r.robot);
      if (std::isfinite(r.dot_rms)) dot_rms.push_back(r.dot_rms), disp_rms.push_back(r.disp_rms);
      if (!(r.robot >= 1.0 - 1e-9) || !(std::abs(r.sensor) > 0)) continue;
      fem_rel.push_back(std::isfinite(r.fem) ? (r.fem - r.sensor) / r.sensor : 1.0);
      reg_rel.push_back(std::isfinite(r.fem_reg) ? (r.fem_reg - r.sensor) / r.sensor : 1.0);
      roark_rel.push_back(std::isfinite(r.roark) ? (r.roark - r.sensor) / r.sensor : 1.0);
    }
    const std::string prefix = std::string(kName) + "." + lc.name + ".";
    if (!disp_err.empty()) result.metrics[prefix + "center_disp_rms_mm"] = rms(disp_err);
    result.metrics[prefix + "force_fem_rms_rel"] = rms(reg_rel);
    result.metrics[prefix + "force_fem_prescribed_rms_rel"] = rms(fem_rel);
    result.metrics[prefix + "force_roark_rms_rel"] = rms(roark_rel);
    if (!dot_rms.empty()) {
      result.metrics[prefix + "dot_position_rms_mm"] = rms(dot_rms);
      result.metrics[prefix + "dot_displacement_rms_mm"] = rms(disp_rms);
    }
    if (!recorded) result.metrics[prefix + "reference_stiffness_N_per_mm"] = k_ref;
    if (lc.name == "centre") {
      if (!disp_err.empty()) result.metrics["indentation.center_disp_rms_mm"] = rms(disp_err);
      // The FEM force from vision is the regularised estimate (fem/force_estimator.hpp): prescribing
      // the noisy dot positions as displacements turns tracking noise into stiffness times noise,
      // which the prescribed estimate below shows.
      result.metrics["indentation.force_fem_rms_rel"] = rms(reg_rel);
      result.metrics["indentation.force_fem_prescribed_rms_rel"] = rms(fem_rel);
      result.metrics["indentation.force_roark_rms_rel"] = rms(roark_rel);
    }

    md << "### Load " << lc.name << " at (" << lc.centre.x() << ", " << lc.centre.y() << ") mm\n\n";
    if (!disp_err.empty())
      md << "- centre node displacement, vision vs robot: RMS " << rms(disp_err) << " mm\n";
    md << "- force RMS error relative to the sensor (1-5 mm): FEM (regularised estimate) "
       << 100 * rms(reg_rel) << " %, Roark " << 100 * rms(roark_rel) << " %, FEM with the dots prescribed "
       << 100 * rms(fem_rel) << " % (tracking noise times the local stiffness of a node)\n";
    if (!dot_rms.empty())
      md << "- dots: 3-D position RMS " << rms(dot_rms) << " mm, displacement RMS " << rms(disp_rms)
         << " mm\n";
    if (!recorded) md << "- reference (finer mesh, rigid tip) stiffness " << k_ref << " N/mm\n";

    if (o.charts) {
      std::vector<double> robot, vision_d, sensor, fem_f, reg_f, roark_f;
      for (const Row& r : rows) {
        robot.push_back(r.robot);
        vision_d.push_back(std::isfinite(r.vision) ? r.vision : 0.0);
        sensor.push_back(r.sensor);
        fem_f.push_back(std::isfinite(r.fem) ? r.fem : 0.0);
        reg_f.push_back(std::isfinite(r.fem_reg) ? r.fem_reg : 0.0);
        roark_f.push_back(std::isfinite(r.roark) ? r.roark : 0.0);
      }
      const auto fig6 = dir / ("figure6_" + lc.name + ".png");
      const auto fig7 = dir / ("figure7_" + lc.name + ".png");
      std::vector<double> index(rows.size());
      for (size_t k = 0; k < rows.size(); ++k) index[k] = static_cast<double>(k);
      render::write_xy_chart(
          fig6, {"Centre node displacement (paper Fig. 6), load " + lc.name, "step", "displacement (mm)"},
          {{"robot kinematics", index, robot, render::SeriesStyle::line, {}},
           {"vision", index, vision_d, render::SeriesStyle::points, {}}});
      render::write_xy_chart(fig7,
                             {"Force (paper Fig. 7), load " + lc.name, "robot deflection (mm)", "force (N)"},
                             {{"force sensor", robot, sensor, render::SeriesStyle::points, {}},
                              {"FEM, dots prescribed", robot, fem_f, render::SeriesStyle::line, {}},
                              {"FEM from vision (regularised)", robot, reg_f, render::SeriesStyle::line, {}},
                              {"Roark from vision", robot, roark_f, render::SeriesStyle::line, {}}});
      md << "\n![Figure 6](" << kName << "/" << fig6.filename().string() << ") ![Figure 7](" << kName << "/"
         << fig7.filename().string() << ")\n";
      result.files.push_back(fig6);
      result.files.push_back(fig7);
    }
    md << "\n";
  }
  md << "Table: `" << kName << "/indentation.csv`; ParaView series: `" << kName << "/indentation_*.pvd`.\n\n";
  result.files.push_back(dir / "indentation.csv");
  result.report = md.str();
  return result;
}

}  // namespace beatsim::app::experiments
