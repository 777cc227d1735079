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

// Set-up: what every load case shares. The estimator is the scene's own mesh, dots tracked, rim
// clamped. Built in place (the estimator refers to the model).
struct Setup {
  explicit Setup(const Options& o);
  mesh::Scene scene;
  bool recorded;
  vision::StereoRig rig;
  fem::Plate plate;
  std::filesystem::path dir;
  mesh::TetMesh est;
  fem::FemModel clamped;
  fem::ForceEstimator estimator;
  Eigen::MatrixX2d dots_xy;
  vision::Rectifier rectifier;
  std::vector<LoadCase> cases;
  double step;
};

mesh::Scene membrane_scene(const Options& o) {
  mesh::Scene scene = mesh::load_scene(o.scene.empty() ? "membrane" : o.scene, o.overrides);
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() +
                                ": the indentation experiment needs a membrane scene");
  return scene;
}

std::filesystem::path made_dir(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  return dir;
}

mesh::TetMesh estimator_mesh(const mesh::Scene& scene) {
  progress(kName, "meshing and factorising the estimator model");
  return mesh::make_mesh(scene);
}

// Top-face nodes at least 1 mm inside the rim: where the estimator may locate the load.
std::vector<int> load_candidates(const mesh::TetMesh& est, double radius) {
  std::vector<int> candidates;
  for (int n : est.set("top"))
    if (est.nodes.row(n).head<2>().norm() < radius - 1.0) candidates.push_back(n);
  return candidates;
}

Eigen::MatrixX2d dot_matrix(const std::vector<Eigen::Vector2d>& dots) {
  Eigen::MatrixX2d xy(static_cast<Eigen::Index>(dots.size()), 2);
  for (size_t k = 0; k < dots.size(); ++k) xy.row(static_cast<Eigen::Index>(k)) = dots[k].transpose();
  return xy;
}

std::vector<LoadCase> load_cases(const Options& o, bool recorded) {
  std::vector<LoadCase> cases{{"centre", {0, 0}}};
  if (!recorded) {
    cases.push_back({"between_dots", {7.5, 5.0}});
    if (!o.quick) cases.insert(cases.begin() + 1, LoadCase{"at_dot", {15.0, 0.0}});
  }
  return cases;
}

Setup::Setup(const Options& o)
    : scene(membrane_scene(o)),
      recorded(!o.left.empty()),
      rig(vision::read_rig(recorded && !o.rig.empty() ? o.rig : scene.rig.string())),
      plate{scene.material.E, scene.material.nu, scene.membrane.radius, scene.membrane.thickness},
      dir(made_dir(o.out / kName)),
      est(estimator_mesh(scene)),
      clamped(est, scene.material, fem::Constraints().clamp(est.set("clamp"))),
      estimator(clamped, est.set("dots"), load_candidates(est, scene.membrane.radius)),
      dots_xy(dot_matrix(scene.membrane.dots)),
      rectifier(rig),
      cases(load_cases(o, recorded)),
      step(o.quick ? 1.0 : 0.5) {}

// What one load case is measured against: the twin's reference (a finer mesh with the tip circle
// at the load, indented by a bonded rigid tip; the field per mm of tip travel and its stiffness),
// or recorded frames with the robot's and the sensor's CSVs.
struct Truth {
  std::unique_ptr<fem::TopFaceGrid> field;
  double k_ref = 0;
  std::vector<double> robot_steps, sensor_steps;
  std::unique_ptr<vision::StereoSequence> frames;
};

Truth make_truth(const Setup& s, const Options& o, const LoadCase& lc) {
  Truth t;
  if (s.recorded) {
    t.frames = std::make_unique<vision::StereoSequence>(vision::StereoSequence::pair(o.left, o.right));
    if (!o.robot_csv.empty()) t.robot_steps = read_column_csv(o.robot_csv, "deflection_mm");
    if (!o.sensor_csv.empty()) t.sensor_steps = read_column_csv(o.sensor_csv, "force_N");
    return t;
  }
  progress(kName, "load " + lc.name + ": reference model (finer mesh, rigid tip)");
  mesh::Scene fine = s.scene;
  fine.mesh.refine += 1;
  const mesh::TetMesh ref = mesh::make_membrane_mesh(fine, {lc.centre});
  const std::vector<int>& tip = ref.set("tip0");
  fem::Constraints bc;
  bc.clamp(ref.set("clamp"));
  for (int n : tip) bc.prescribe(n, {0, 0, -1});
  const fem::FemModel ref_model(ref, s.scene.material, bc);
  fem::FemState st = ref_model.make_state();
  ref_model.solve(bc, st);
  for (int n : tip) t.k_ref -= st.reaction(3 * n + 2);
  t.field = std::make_unique<fem::TopFaceGrid>(ref, st.u, s.scene.membrane.radius + 0.5, 0.1);
  for (double d = 0; d <= 5.0 + 1e-9; d += s.step) t.robot_steps.push_back(d);
  return t;
}

// The dot nearest the load (its displacement is the "centre node" of paper Fig. 6).
int centre_dot(const std::vector<Eigen::Vector2d>& dots, const Eigen::Vector2d& centre) {
  int best = 0;
  for (size_t k = 0; k < dots.size(); ++k)
    if ((dots[k] - centre).norm() < (dots[static_cast<size_t>(best)] - centre).norm())
      best = static_cast<int>(k);
  return best;
}

// One load case's stages: the dot tracker, the vision-driven FEM (fresh, so each run starts at
// rest: the jump guard follows one run), the twin's renderer, the ParaView series.
struct CaseRun {
  CaseRun(const Setup& s, const Options& o, const LoadCase& lc);
  const LoadCase& lc;
  Truth truth;
  vision::DotTracker tracker;
  fem::VisionDrivenSolver driven;
  std::unique_ptr<vision::TwinRenderer> renderer;
  render::PvdSeries pvd;
  Eigen::MatrixX3d rest;
  int centre;
  bool dot_under_tip;
};

// The membrane's dots are dark on light rubber, about 130 px^2 at 250 mm with the default rig.
vision::DotTrackerParams membrane_dot_params() {
  vision::DotTrackerParams p;
  p.track.blob.polarity = vision::Polarity::dark;
  p.track.blob.max_area = 400;
  return p;
}

std::unique_ptr<vision::TwinRenderer> twin_renderer(const Setup& s, const Options& o) {
  if (s.recorded) return nullptr;
  vision::Imaging imaging;
  imaging.supersample = o.supersample;
  return std::make_unique<vision::TwinRenderer>(s.rig, imaging);
}

CaseRun::CaseRun(const Setup& s, const Options& o, const LoadCase& load)
    : lc(load),
      truth(make_truth(s, o, load)),
      tracker(s.rectifier, s.scene.membrane.dots, membrane_dot_params()),
      driven(s.est, s.scene.material, s.est.set("clamp"), s.est.set("dots")),
      renderer(twin_renderer(s, o)),
      pvd(s.dir / ("indentation_" + load.name + ".pvd")),
      centre(centre_dot(s.scene.membrane.dots, load.centre)),
      dot_under_tip((s.scene.membrane.dots[static_cast<size_t>(centre)] - load.centre).norm() <
                    s.scene.mesh.indenter_radius) {}

// The stereo pair of step i: recorded, or rendered by the twin from the reference field at the
// robot's deflection (the true dot positions and the sensor's reading with it). False: no more.
bool next_frame(CaseRun& c, const Setup& s, const Options& o, int i, std::mt19937& rng, Row& row,
                std::vector<Eigen::Vector3d>& truth_dots, cv::Mat& left, cv::Mat& right) {
  const Truth& t = c.truth;
  if (s.recorded) {
    if (!t.frames->next(left, right)) return false;
    row.robot = i < static_cast<int>(t.robot_steps.size()) ? t.robot_steps[static_cast<size_t>(i)] : kNaN;
    row.sensor = i < static_cast<int>(t.sensor_steps.size()) ? t.sensor_steps[static_cast<size_t>(i)] : kNaN;
    return true;
  }
  if (i >= static_cast<int>(t.robot_steps.size())) return false;
  row.robot = t.robot_steps[static_cast<size_t>(i)];
  const double delta = row.robot;
  const fem::TopFaceGrid* field = t.field.get();
  vision::TwinMembrane m;
  m.radius = s.scene.membrane.radius;
  m.dots = s.scene.membrane.dots;
  m.displacement = [field, delta](double x, double y) { return Eigen::Vector3d(delta * (*field)(x, y)); };
  const vision::MembraneSurface surface(m);
  truth_dots = surface.dot_positions();
  const auto seed = static_cast<std::uint64_t>(o.seed) * 1000 + static_cast<std::uint64_t>(i);
  const auto images = c.renderer->render(surface, seed, vision::jittered_lighting(0.05, seed),
                                         vision::jittered_lighting(0.05, seed + 500));
  left = images.left;
  right = images.right;
  row.sensor = sensor_reading(t.k_ref * delta, rng);
  return true;
}

// Tracked dots -> displacements from the first frame and validity; against the twin's truth
// (when there is one) the 3-D errors of positions and displacements.
void measure(CaseRun& c, const Setup& s, int i, const vision::TrackedNodes& t,
             const std::vector<Eigen::Vector3d>& truth_dots, Row& row, Eigen::MatrixX3d& d,
             std::vector<std::uint8_t>& valid) {
  const auto& dots = s.scene.membrane.dots;
  const Eigen::Index n = static_cast<Eigen::Index>(t.points.size());
  if (i == 0) {
    c.rest.resize(n, 3);
    for (Eigen::Index k = 0; k < n; ++k) c.rest.row(k) = t.points[static_cast<size_t>(k)].world.transpose();
  }
  d.resize(n, 3);
  valid.assign(static_cast<size_t>(n), 0);
  std::vector<double> pos_err, disp_err;
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto kk = static_cast<size_t>(k);
    const auto& p = t.points[kk];
    valid[kk] = p.valid && t.points.size() == dots.size();
    d.row(k) = (p.world - c.rest.row(k).transpose()).transpose();
    row.valid += valid[kk];
    if (!truth_dots.empty() && p.valid) {
      const Eigen::Vector3d truth_rest(dots[kk].x(), dots[kk].y(), 0);
      pos_err.push_back((p.world - truth_dots[kk]).norm());
      disp_err.push_back((d.row(k).transpose() - (truth_dots[kk] - truth_rest)).norm());
    }
  }
  if (!pos_err.empty()) row.dot_rms = rms(pos_err), row.disp_rms = rms(disp_err);
  if (valid[static_cast<size_t>(c.centre)]) row.vision = -d(c.centre, 2);
  if (!truth_dots.empty()) row.truth = -truth_dots[static_cast<size_t>(c.centre)].z();
}

// The forces from the tracked displacements: FEM with the dots prescribed, the regularised
// estimate (fem/force_estimator.hpp) with the load it locates, and Roark at that location.
void estimate_forces(CaseRun& c, const Setup& s, const Eigen::MatrixX3d& d,
                     const std::vector<std::uint8_t>& valid, Row& row) {
  const fem::VisionFrame& f = c.driven.frame(d, valid);
  if (f.ok) row.fem = -f.total_force.z();
  const fem::ForceEstimate e = s.estimator.estimate(d, valid);
  if (e.ok) {
    row.fem_reg = e.force;
    row.located = e.location;
    row.roark = fem::roark_force_from_tracks(s.dots_xy, d, valid, e.location, s.plate);
  }
}

// The step's files and lines: the estimator's displacement field (.vtu in the series), progress,
// the CSV row.
void write_step(CaseRun& c, const Setup& s, int i, const Row& row, std::ostream& csv) {
  const LoadCase& lc = c.lc;
  const std::string vtu = "indentation_" + lc.name + "_" + std::to_string(i) + ".vtu";
  render::VolumeFields fields;
  fields.displacement = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      c.driven.state().u.data(), s.est.node_count(), 3);
  render::write_vtu(s.dir / vtu, s.est, fields);
  c.pvd.add(static_cast<double>(i), vtu);  // the robot holds each step for 1 s
  progress(kName, "load " + lc.name + ": step " + std::to_string(i) + " robot " + std::to_string(row.robot) +
                      " mm, vision " + std::to_string(row.vision) + " mm, sensor " +
                      std::to_string(row.sensor) + " N, FEM " + std::to_string(row.fem) + " N, regularised " +
                      std::to_string(row.fem_reg) + " N, Roark " + std::to_string(row.roark) + " N");
  csv << lc.name << "," << lc.centre.x() << "," << lc.centre.y() << "," << i << "," << row.robot << ","
      << row.vision << "," << row.truth << "," << row.sensor << "," << row.fem << "," << row.fem_reg << ","
      << row.roark << "," << row.located.x() << "," << row.located.y() << "," << row.valid << ","
      << row.dot_rms << "," << row.disp_rms << "\n";
}

// Run: every step of one load case, tracked and estimated.
std::vector<Row> run_case(CaseRun& c, const Setup& s, const Options& o, std::mt19937& rng,
                          std::ostream& csv) {
  std::vector<Row> rows;
  cv::Mat left, right;
  for (int i = 0;; ++i) {
    Row row;
    std::vector<Eigen::Vector3d> truth_dots;
    if (!next_frame(c, s, o, i, rng, row, truth_dots, left, right)) break;
    Eigen::MatrixX3d d;
    std::vector<std::uint8_t> valid;
    measure(c, s, i, c.tracker.track(left, right), truth_dots, row, d, valid);
    estimate_forces(c, s, d, valid, row);
    rows.push_back(row);
    write_step(c, s, i, row, csv);
  }
  c.pvd.flush();
  return rows;
}

// The errors of one load case: centre displacement against the robot over every step (dot under
// the tip only); forces relative to the sensor over the 1-5 mm steps.
struct CaseErrors {
  std::vector<double> disp_err, fem_rel, reg_rel, roark_rel, dot_rms, disp_rms;
};

CaseErrors case_errors(const std::vector<Row>& rows, bool dot_under_tip) {
  CaseErrors e;
  for (const Row& r : rows) {
    if (dot_under_tip && std::isfinite(r.vision) && std::isfinite(r.robot))
      e.disp_err.push_back(r.vision - r.robot);
    if (std::isfinite(r.dot_rms)) e.dot_rms.push_back(r.dot_rms), e.disp_rms.push_back(r.disp_rms);
    if (!(r.robot >= 1.0 - 1e-9) || !(std::abs(r.sensor) > 0)) continue;
    e.fem_rel.push_back(std::isfinite(r.fem) ? (r.fem - r.sensor) / r.sensor : 1.0);
    e.reg_rel.push_back(std::isfinite(r.fem_reg) ? (r.fem_reg - r.sensor) / r.sensor : 1.0);
    e.roark_rel.push_back(std::isfinite(r.roark) ? (r.roark - r.sensor) / r.sensor : 1.0);
  }
  return e;
}

void add_metrics(const LoadCase& lc, const CaseErrors& e, bool recorded, double k_ref,
                 std::map<std::string, double>& metrics) {
  const std::string prefix = std::string(kName) + "." + lc.name + ".";
  if (!e.disp_err.empty()) metrics[prefix + "center_disp_rms_mm"] = rms(e.disp_err);
  metrics[prefix + "force_fem_rms_rel"] = rms(e.reg_rel);
  metrics[prefix + "force_fem_prescribed_rms_rel"] = rms(e.fem_rel);
  metrics[prefix + "force_roark_rms_rel"] = rms(e.roark_rel);
  if (!e.dot_rms.empty()) {
    metrics[prefix + "dot_position_rms_mm"] = rms(e.dot_rms);
    metrics[prefix + "dot_displacement_rms_mm"] = rms(e.disp_rms);
  }
  if (!recorded) metrics[prefix + "reference_stiffness_N_per_mm"] = k_ref;
  if (lc.name != "centre") return;
  if (!e.disp_err.empty()) metrics["indentation.center_disp_rms_mm"] = rms(e.disp_err);
  // The FEM force from vision is the regularised estimate (fem/force_estimator.hpp): prescribing
  // the noisy dot positions as displacements turns tracking noise into stiffness times noise,
  // which the prescribed estimate below shows.
  metrics["indentation.force_fem_rms_rel"] = rms(e.reg_rel);
  metrics["indentation.force_fem_prescribed_rms_rel"] = rms(e.fem_rel);
  metrics["indentation.force_roark_rms_rel"] = rms(e.roark_rel);
}

void write_case_section(std::ostream& md, const LoadCase& lc, const CaseErrors& e, bool recorded,
                        double k_ref) {
  md << "### Load " << lc.name << " at (" << lc.centre.x() << ", " << lc.centre.y() << ") mm\n\n";
  if (!e.disp_err.empty())
    md << "- centre node displacement, vision vs robot: RMS " << rms(e.disp_err) << " mm\n";
  md << "- force RMS error relative to the sensor (1-5 mm): FEM (regularised estimate) "
     << 100 * rms(e.reg_rel) << " %, Roark " << 100 * rms(e.roark_rel) << " %, FEM with the dots prescribed "
     << 100 * rms(e.fem_rel) << " % (tracking noise times the local stiffness of a node)\n";
  if (!e.dot_rms.empty())
    md << "- dots: 3-D position RMS " << rms(e.dot_rms) << " mm, displacement RMS " << rms(e.disp_rms)
       << " mm\n";
  if (!recorded) md << "- reference (finer mesh, rigid tip) stiffness " << k_ref << " N/mm\n";
}

// Paper Figs. 6 and 7 for one load case (lost values drawn as 0).
void write_case_charts(const Setup& s, const LoadCase& lc, const std::vector<Row>& rows, std::ostream& md,
                       Result& result) {
  const auto finite_or_zero = [](double v) { return std::isfinite(v) ? v : 0.0; };
  std::vector<double> robot, vision_d, sensor, fem_f, reg_f, roark_f, index;
  for (const Row& r : rows) {
    index.push_back(static_cast<double>(index.size()));
    robot.push_back(r.robot);
    vision_d.push_back(finite_or_zero(r.vision));
    sensor.push_back(r.sensor);
    fem_f.push_back(finite_or_zero(r.fem));
    reg_f.push_back(finite_or_zero(r.fem_reg));
    roark_f.push_back(finite_or_zero(r.roark));
  }
  const auto fig6 = s.dir / ("figure6_" + lc.name + ".png");
  const auto fig7 = s.dir / ("figure7_" + lc.name + ".png");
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

std::ofstream open_table(const std::filesystem::path& file) {
  std::ofstream csv(file);
  csv << "load_case,load_x_mm,load_y_mm,step,robot_deflection_mm,vision_deflection_mm,true_deflection_mm,"
         "force_sensor_N,force_fem_N,force_fem_regularised_N,force_roark_N,located_x_mm,located_y_mm,dots_"
         "valid,"
         "dot_position_rms_mm,dot_displacement_rms_mm\n";
  csv.precision(8);
  return csv;
}

}  // namespace

Result indentation(const Options& o) {
  const Setup s(o);
  const auto& g = s.scene.membrane;
  Result result;
  std::mt19937 rng(o.seed);
  std::ostringstream md;
  md << "## Experiment 5.1: force from vision on the membrane\n\n"
     << "Membrane E = " << s.scene.material.E << " MPa, nu = " << s.scene.material.nu << ", a = " << g.radius
     << " mm, t = " << g.thickness << " mm; " << g.dots.size() << " dots; estimator mesh "
     << s.est.node_count() << " nodes, " << s.est.tet_count() << " tets (order " << s.est.order() << ").\n\n";
  std::ofstream csv = open_table(s.dir / "indentation.csv");
  for (const LoadCase& lc : s.cases) {
    CaseRun c(s, o, lc);
    const std::vector<Row> rows = run_case(c, s, o, rng, csv);
    result.files.push_back(c.pvd.file());
    const CaseErrors e = case_errors(rows, c.dot_under_tip);
    add_metrics(lc, e, s.recorded, c.truth.k_ref, result.metrics);
    write_case_section(md, lc, e, s.recorded, c.truth.k_ref);
    if (o.charts) write_case_charts(s, lc, rows, md, result);
    md << "\n";
  }
  md << "Table: `" << kName << "/indentation.csv`; ParaView series: `" << kName << "/indentation_*.pvd`.\n\n";
  result.files.push_back(s.dir / "indentation.csv");
  result.report = md.str();
  return result;
}

}  // namespace beatsim::app::experiments
