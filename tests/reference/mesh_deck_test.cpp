// The reference's own mesh, deck writer and .dat reader, without running CalculiX.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "apps/reference/calculix.hpp"
#include "apps/reference/deck.hpp"
#include "apps/reference/half_disc_mesh.hpp"
#include "apps/reference/reference.hpp"

namespace beatsim::reference {
namespace {

ReferenceProblem problem_at(double x, double y, int level) {
  ReferenceProblem p;
  p.load_point = {x, y};
  p.levels = {0, 1, 2};
  p.mesh_level = level;
  return p;
}

Eigen::Vector3d node(const HalfDiscMesh& m, int id) { return m.nodes.row(id).transpose(); }

class MeshCase : public ::testing::TestWithParam<std::tuple<double, double, int>> {};

TEST_P(MeshCase, ElementsArePositiveAndSetsLieWhereTheyClaim) {
  const auto [x, y, level] = GetParam();
  const ReferenceProblem p = problem_at(x, y, level);
  const HalfDiscMesh m = half_disc_mesh(p);
  const double a = p.membrane.radius, t = p.membrane.thickness;
  std::set<int> used;
  for (const auto& h : m.hexes) {
    // Jacobian of the corner trilinear map at the element centre: (1->2) x (1->4) . (1->5) > 0.
    const Eigen::Vector3d dr = (node(m, h[1]) + node(m, h[2]) - node(m, h[0]) - node(m, h[3])) / 2;
    const Eigen::Vector3d dt = (node(m, h[3]) + node(m, h[2]) - node(m, h[0]) - node(m, h[1])) / 2;
    const Eigen::Vector3d dz = node(m, h[4]) - node(m, h[0]);
    EXPECT_GT(dr.cross(dt).dot(dz), 0);
    used.insert(h.begin(), h.end());
  }
  for (const auto& w : m.wedges) {
    EXPECT_GT((node(m, w[1]) - node(m, w[0]))
                  .cross(node(m, w[2]) - node(m, w[0]))
                  .dot(node(m, w[3]) - node(m, w[0])),
              0);
    used.insert(w.begin(), w.end());
  }
  EXPECT_EQ(static_cast<Eigen::Index>(used.size()), m.nodes.rows()) << "every node belongs to an element";
  EXPECT_EQ(*used.begin(), 0);
  const Eigen::Vector2d p_local(m.r0, 0);
  for (int n : m.rim) EXPECT_NEAR(m.nodes.row(n).head<2>().norm(), a, 1e-9);
  for (int n : m.symmetry) EXPECT_NEAR(m.nodes(n, 1), 0, 1e-9);
  for (int n : m.top) EXPECT_NEAR(m.nodes(n, 2), 0, 1e-12);
  for (int n : m.footprint)
    EXPECT_LE((m.nodes.row(n).head<2>().transpose() - p_local).norm(), p.tip_radius + 1e-9);
  EXPECT_NEAR(m.nodes.col(2).minCoeff(), -t, 1e-12);
  EXPECT_NEAR((m.nodes.row(m.load_node).head<2>().transpose() - p_local).norm(), 0, 1e-12);
  EXPECT_NEAR(m.r0, std::hypot(x, y), 1e-12);
  // The inverse map returns each top node's half-indices.
  for (int j = 1; j < m.nj; ++j)
    for (int i = 0; i < m.ni; ++i) {
      const int id = m.at(i, j, m.nk - 1);
      if (id < 0) continue;
      const Eigen::Vector2d g = m.grid_coordinates(m.nodes.row(id).head<2>().transpose());
      EXPECT_NEAR(g.x(), i, 1e-9) << "node " << id;
      EXPECT_NEAR(g.y(), j, 1e-9) << "node " << id;
    }
}

INSTANTIATE_TEST_SUITE_P(LoadPoints, MeshCase,
                         ::testing::Values(std::tuple{0.0, 0.0, 1}, std::tuple{15.0, 10.0, 1},
                                           std::tuple{-20.0, 5.0, 2}, std::tuple{0.0, -30.0, 1}));

TEST(FullDisc, CoversTheDiscOnceWithPositiveTetrahedra) {
  for (const auto& xy : {Eigen::Vector2d(0, 0), Eigen::Vector2d(15, 10)}) {
    ReferenceResult r;
    r.problem = problem_at(xy.x(), xy.y(), 1);
    r.mesh = std::make_shared<const HalfDiscMesh>(half_disc_mesh(r.problem));
    r.rows.resize(1);
    r.displacement.assign(1, Eigen::MatrixX3d::Zero(r.mesh->nodes.rows(), 3));
    std::vector<Eigen::MatrixX3d> u;
    const mesh::TetMesh disc = full_disc(r, u);
    double volume = 0;
    for (int e = 0; e < disc.tet_count(); ++e) {
      const Eigen::Vector3d p0 = disc.nodes.row(disc.tets(e, 0)).transpose();
      const double v = (disc.nodes.row(disc.tets(e, 1)).transpose() - p0)
                           .cross(disc.nodes.row(disc.tets(e, 2)).transpose() - p0)
                           .dot(disc.nodes.row(disc.tets(e, 3)).transpose() - p0) /
                       6;
      EXPECT_GT(v, 0);
      volume += v;
    }
    const double exact = std::numbers::pi * 39.0 * 39.0 * 1.6;
    // Straight tetrahedra on the corner nodes: the rim becomes a polygon of 2 x 12 chords.
    EXPECT_NEAR(volume / exact, 1.0, 0.02);
    EXPECT_LT(volume, exact);
    ASSERT_EQ(u.size(), 1u);
    // Both halves are there: across the load's line, the top nodes reach the rim on either side.
    const Eigen::Vector2d across = Eigen::Rotation2Dd(r.mesh->phi) * Eigen::Vector2d(0, 1);
    double lo = 0, hi = 0;
    for (int n : disc.set("top")) {
      const double s = disc.nodes.row(n).head<2>().dot(across);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    EXPECT_LT(lo, -30);
    EXPECT_GT(hi, 30);
  }
}

TEST(SurfaceDisplacement, ReturnsNodalValuesAndTheirMirrorImages) {
  ReferenceResult r;
  r.problem = problem_at(15, 10, 1);
  r.mesh = std::make_shared<const HalfDiscMesh>(half_disc_mesh(r.problem));
  const HalfDiscMesh& m = *r.mesh;
  r.rows.resize(1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::MatrixX3d u(m.nodes.rows(), 3);
  for (Eigen::Index n = 0; n < u.rows(); ++n) u.row(n) << U(rng), U(rng), U(rng);
  r.displacement = {u};
  const Eigen::Rotation2Dd rot(m.phi);
  for (int j = 2; j < m.nj; ++j)
    for (int i = 1; i + 1 < m.ni; ++i) {
      const int id = m.at(i, j, m.nk - 1);
      if (id < 0) continue;
      const Eigen::Vector2d local = m.nodes.row(id).head<2>().transpose();
      const Eigen::Vector2d want = rot * u.row(id).head<2>().transpose();
      const Eigen::Vector3d got = r.surface_displacement(0, rot * local);
      EXPECT_NEAR((got.head<2>() - want).norm(), 0, 1e-8);
      EXPECT_NEAR(got.z(), u(id, 2), 1e-8);
      // The mirror point (y -> -y in the local frame) has the mirrored displacement.
      const Eigen::Vector2d mirrored = rot * Eigen::Vector2d(local.x(), -local.y());
      const Eigen::Vector2d want_m = rot * Eigen::Vector2d(u(id, 0), -u(id, 1));
      EXPECT_NEAR((r.surface_displacement(0, mirrored).head<2>() - want_m).norm(), 0, 1e-8);
    }
  EXPECT_THROW(r.surface_displacement(0, {40, 0}), std::out_of_range);
  EXPECT_THROW(r.surface_displacement(1, {0, 0}), std::out_of_range);
}

// The data lines of a deck, split at commas (keyword and comment lines skipped).
std::vector<std::vector<std::string>> data_lines(const std::string& deck) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(deck);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '*') continue;
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string f;
    while (std::getline(s, f, ',')) fields.push_back(f);
    lines.push_back(fields);
  }
  return lines;
}

TEST(Deck, IsDeterministicHashedByContentAndWithinCalculixLimits) {
  ReferenceProblem p = problem_at(15, 10, 1);
  const std::string a = deck_text(p), b = deck_text(p);
  EXPECT_EQ(a, b);
  EXPECT_EQ(deck_hash(a), deck_hash(b));
  EXPECT_EQ(deck_hash(a).size(), 16u);
  for (const auto& fields : data_lines(a)) EXPECT_LE(fields.size(), 16u);
  EXPECT_EQ(a.find("NLGEOM"), std::string::npos);
  EXPECT_NE(a.find("*ELASTIC\n27.2, 0.45\n"), std::string::npos);
  ReferenceProblem stiffer = p;
  stiffer.membrane.E = 27.3;
  EXPECT_NE(deck_hash(deck_text(stiffer)), deck_hash(a));
  ReferenceProblem nl = p;
  nl.nonlinear = true;
  nl.material = Material::neo_hookean;
  const std::string d = deck_text(nl);
  EXPECT_NE(d.find("*STEP, NLGEOM"), std::string::npos);
  EXPECT_NE(d.find("*TIME POINTS, NAME=OUT\n0.5,\n1\n"), std::string::npos);
  // Neo-Hooke from E, nu: C10 = E / (4 (1 + nu)), D1 = 6 (1 - 2 nu) / E.
  const auto at = d.find("*HYPERELASTIC, NEO HOOKE\n");
  ASSERT_NE(at, std::string::npos);
  std::istringstream s(d.substr(at + 25));
  double c10 = 0, d1 = 0;
  char comma = 0;
  s >> c10 >> comma >> d1;
  EXPECT_NEAR(c10, 27.2 / (4 * 1.45), 1e-9);
  EXPECT_NEAR(d1, 6 * (1 - 0.9) / 27.2, 1e-9);
  // The rigid tip is prescribed on the footprint, the rim clamped, the plane symmetric.
  EXPECT_NE(a.find("RIM, 1, 3, 0."), std::string::npos);
  EXPECT_NE(a.find("SYM, 2, 2, 0."), std::string::npos);
  EXPECT_NE(a.find("TIP, 3, 3, -2\n"), std::string::npos);
}

TEST(Problem, RejectsWhatCannotBeSolvedAsPosed) {
  ReferenceProblem p = problem_at(0, 0, 1);
  EXPECT_NO_THROW(validate(p));
  auto bad = [&](auto change) {
    ReferenceProblem q = p;
    change(q);
    EXPECT_THROW(validate(q), std::invalid_argument);
  };
  bad([](ReferenceProblem& q) { q.material = Material::neo_hookean; });
  bad([](ReferenceProblem& q) { q.load_point = {37, 0}; });
  bad([](ReferenceProblem& q) { q.membrane.nu = 0.5; });
  bad([](ReferenceProblem& q) { q.levels = {1, 1}; });
  bad([](ReferenceProblem& q) { q.levels = {0}; });
  bad([](ReferenceProblem& q) { q.levels = {}; });
  bad([](ReferenceProblem& q) { q.mesh_level = 7; });
  bad([](ReferenceProblem& q) { q.tip_radius = 0; });
}

TEST(DatReader, ReadsTotalsAndNodalBlocksAndRejectsGarbage) {
  const std::string dat =
      "\n total force (fx,fy,fz) for set TIP and time  0.5000000E+00\n\n"
      "        1.000000E-01 -2.000000E-17  -3.500000E+00\n\n"
      " displacements (vx,vy,vz) for set NALL and time  0.5000000E+00\n\n"
      "         1  1.000000E-02  2.000000E-03 -5.000000E-01\n"
      "        12 -1.000000E-02  0.000000E+00 -4.000000E-01\n";
  const auto blocks = parse_dat(dat, "x.dat");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[0].quantity, "total force");
  EXPECT_EQ(blocks[0].set, "TIP");
  EXPECT_DOUBLE_EQ(blocks[0].time, 0.5);
  ASSERT_EQ(blocks[0].rows.size(), 1u);
  EXPECT_DOUBLE_EQ(blocks[0].rows[0].second[2], -3.5);
  EXPECT_EQ(blocks[1].quantity, "displacements");
  ASSERT_EQ(blocks[1].rows.size(), 2u);
  EXPECT_EQ(blocks[1].rows[1].first, 12);
  EXPECT_DOUBLE_EQ(blocks[1].rows[1].second[2], -0.4);
  EXPECT_THROW(parse_dat(dat + "  1 2 3 4 5\n", "x.dat"), CalculixError);
}

}  // namespace
}  // namespace beatsim::reference
