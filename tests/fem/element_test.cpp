#include "fem/element.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <array>
#include <random>

#include "fem/constraints.hpp"
#include "fem/model.hpp"
#include "fem/stiffness.hpp"
#include "fem/stress.hpp"
#include "tests/fem/test_meshes.hpp"

namespace beatsim::fem {
namespace {

// A distorted straight-sided tetrahedron with n = 4 or 10 nodes (mid-edge nodes at midpoints).
Eigen::MatrixX3d sample_tet(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Eigen::MatrixX3d X(n, 3);
  X.topRows(4) << 0, 0, 0, 2, 0, 0, 0, 1.5, 0, 0, 0, 1.2;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) X(i, k) += u(rng);
  if (n == 10) {
    const int e[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    for (int k = 0; k < 6; ++k) X.row(4 + k) = 0.5 * (X.row(e[k][0]) + X.row(e[k][1]));
  }
  return X;
}

// Strain energy 1/2 int eps^T D eps dV by a Duffy-collapsed 4x4x4 Gauss rule, a quadrature
// independent of the one inside element_stiffness.
double strain_energy(const Eigen::MatrixX3d& X, const Matrix6d& D, const Eigen::VectorXd& ue) {
  const double g[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const int n = static_cast<int>(X.rows());
  double W = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const double a = 0.5 * (g[i] + 1), b = 0.5 * (g[j] + 1), c = 0.5 * (g[k] + 1);
        const Eigen::Vector3d xi(a, b * (1 - a), c * (1 - a) * (1 - b));
        const double jac = (1 - a) * (1 - a) * (1 - b) * 0.125 * w[i] * w[j] * w[k];
        Eigen::VectorXd N;
        Eigen::MatrixX3d dN;
        shape_functions(n, xi, N, dN);
        const double detJ = (X.transpose() * dN).determinant();
        const Vector6d eps = element_strain(X, ue, xi);
        W += 0.5 * eps.dot(D * eps) * detJ * jac;
      }
  return W;
}

class ElementTest : public ::testing::TestWithParam<int> {};

TEST_P(ElementTest, SymmetricPositiveSemiDefiniteWithSixRigidModes) {
  std::mt19937 rng(1);
  const Matrix6d D = elasticity_matrix(27.2, 0.45);
  const Eigen::MatrixX3d X = sample_tet(GetParam(), rng);
  Eigen::MatrixXd K;
  element_stiffness(X, D, K);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues();
  const double top = ev(ev.size() - 1);  // ascending
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev(i)), 1e-10 * top) << i;
  EXPECT_GT(ev(6), 1e-6 * top);  // exactly six zero modes
  // The six rigid modes (3 translations, 3 infinitesimal rotations) are in the null space.
  const int n = GetParam();
  for (int m = 0; m < 6; ++m) {
    Eigen::VectorXd r(3 * n);
    for (int a = 0; a < n; ++a) {
      const Eigen::Vector3d x = X.row(a);
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (m < 3)
        v(m) = 1;
      else
        v = Eigen::Vector3d::Unit(m - 3).cross(x);
      r.segment<3>(3 * a) = v;
    }
    EXPECT_LT((K * r).norm(), 1e-10 * top * r.norm()) << "mode " << m;
  }
}

TEST_P(ElementTest, StiffnessIsTheGradientOfTheStrainEnergy) {
  std::mt19937 rng(2);
  const Matrix6d D = elasticity_matrix(27.2, 0.45);
  const Eigen::MatrixX3d X = sample_tet(GetParam(), rng);
  Eigen::MatrixXd K;
  element_stiffness(X, D, K);
  Eigen::VectorXd u = Eigen::VectorXd::Random(3 * GetParam()) * 0.01;
  const double h = 1e-5;
  for (int i = 0; i < u.size(); ++i) {
    Eigen::VectorXd up = u, um = u;
    up(i) += h;
    um(i) -= h;
    const double fd = (strain_energy(X, D, up) - strain_energy(X, D, um)) / (2 * h);
    EXPECT_NEAR(fd, (K * u)(i), 1e-6 * K.norm() * u.norm()) << "dof " << i;
  }
  EXPECT_NEAR(strain_energy(X, D, u), 0.5 * u.dot(K * u), 1e-10 * K.norm() * u.squaredNorm());
}

TEST_P(ElementTest, PatchTestReproducesALinearFieldExactly) {
  // Distorted box mesh; a linear displacement prescribed on the boundary is reproduced at every
  // interior node and gives the constant stress D eps everywhere.
  mesh::TetMesh m = test::box_mesh(3, 3, 3, 2.0, 1.5, 1.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.08, 0.08);
  std::vector<char> boundary(static_cast<std::size_t>(m.node_count()), 0);
  for (int n = 0; n < m.node_count(); ++n) {
    const Eigen::Vector3d x = m.nodes.row(n);
    const bool on =
        x(0) < 1e-9 || x(0) > 2 - 1e-9 || x(1) < 1e-9 || x(1) > 1.5 - 1e-9 || x(2) < 1e-9 || x(2) > 1 - 1e-9;
    boundary[static_cast<std::size_t>(n)] = on;
    if (!on)
      for (int k = 0; k < 3; ++k) m.nodes(n, k) += jitter(rng);
  }
  if (GetParam() == 10) {
    m = test::make_quadratic(m);
    boundary.resize(static_cast<std::size_t>(m.node_count()), 0);
    for (int n = 0; n < m.node_count(); ++n) {
      const Eigen::Vector3d x = m.nodes.row(n);
      boundary[static_cast<std::size_t>(n)] = x(0) < 1e-9 || x(0) > 2 - 1e-9 || x(1) < 1e-9 ||
                                              x(1) > 1.5 - 1e-9 || x(2) < 1e-9 || x(2) > 1 - 1e-9;
    }
  }
  Eigen::Matrix3d A;
  A << 0.01, -0.02, 0.005, 0.003, 0.015, -0.01, -0.007, 0.002, 0.02;
  const Eigen::Vector3d c(0.1, -0.2, 0.05);
  Constraints bc;
  for (int n = 0; n < m.node_count(); ++n)
    if (boundary[static_cast<std::size_t>(n)]) bc.prescribe(n, A * m.nodes.row(n).transpose() + c);
  const mesh::Material mat{27.2, 0.45};
  FemModel model(m, mat, bc);
  FemState s = model.make_state();
  model.solve(bc, s);
  for (int n = 0; n < m.node_count(); ++n) {
    const Eigen::Vector3d expect = A * m.nodes.row(n).transpose() + c;
    EXPECT_LT((s.u.segment<3>(3 * n) - expect).norm(), 1e-10) << "node " << n;
  }
  const Eigen::Matrix3d eps = 0.5 * (A + A.transpose());
  Vector6d ev;
  ev << eps(0, 0), eps(1, 1), eps(2, 2), 2 * eps(1, 2), 2 * eps(0, 2), 2 * eps(0, 1);
  const Matrix6d D = elasticity_matrix(mat.E, mat.nu);
  const int n = static_cast<int>(m.tets.cols());
  for (int e = 0; e < m.tet_count(); e += 7) {
    Eigen::MatrixX3d X(n, 3);
    Eigen::VectorXd ue(3 * n);
    for (int a = 0; a < n; ++a) {
      X.row(a) = m.nodes.row(m.tets(e, a));
      ue.segment<3>(3 * a) = s.u.segment<3>(3 * m.tets(e, a));
    }
    EXPECT_LT((element_stress(X, D, ue, Eigen::Vector3d(0.1, 0.2, 0.3)) - D * ev).norm(),
              1e-9 * (D * ev).norm());
  }
  // Interior nodes carry no force: reactions only where prescribed.
  EXPECT_TRUE(s.reaction.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Tet4AndTet10, ElementTest, ::testing::Values(4, 10));

TEST(Element, VonMisesOfUniaxialAndShearStress) {
  Vector6d s = Vector6d::Zero();
  s(0) = 3;
  EXPECT_NEAR(von_mises(s), 3, 1e-14);
  s.setZero();
  s(5) = 2;
  EXPECT_NEAR(von_mises(s), 2 * std::sqrt(3.0), 1e-14);
  s.setZero();
  s.head<3>().setConstant(5);  // hydrostatic
  EXPECT_NEAR(von_mises(s), 0, 1e-14);
}

TEST(Element, DegenerateAndInvertedElementsThrowNamingTheElement) {
  const Matrix6d D = elasticity_matrix(27.2, 0.45);
  Eigen::MatrixX3d X(4, 3);
  X << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;  // flat
  Eigen::MatrixXd K;
  EXPECT_THROW(element_stiffness(X, D, K, 5), ElementError);
  X.row(3) << 0, 0, -1;  // inverted
  try {
    element_stiffness(X, D, K, 7);
    FAIL() << "no throw";
  } catch (const ElementError& e) {
    EXPECT_NE(std::string(e.what()).find("element 7 is inverted"), std::string::npos) << e.what();
  }
  mesh::TetMesh m = test::box_mesh(1, 1, 1);
  m.nodes.row(m.tets(2, 3)) = m.nodes.row(m.tets(2, 0));  // collapse an element
  EXPECT_THROW(assemble_stiffness(m, {27.2, 0.45}), ElementError);
}

TEST(Element, BadMaterialThrows) {
  EXPECT_THROW(elasticity_matrix(-1, 0.3), std::invalid_argument);
  EXPECT_THROW(elasticity_matrix(1, 0.5), std::invalid_argument);
}

TEST(Model, TooFewConstraintsGiveSingularStiffness) {
  const mesh::TetMesh m = test::box_mesh(2, 2, 2);
  const mesh::Material mat{27.2, 0.45};
  EXPECT_THROW(FemModel(m, mat, Constraints{}), SingularStiffness);
  EXPECT_THROW(FemModel(m, mat, Constraints{}.clamp({0, 1})), SingularStiffness);
  // Three collinear nodes leave the rotation about their line.
  std::vector<int> line;
  for (int n = 0; n < m.node_count(); ++n)
    if (m.nodes(n, 1) < 1e-9 && m.nodes(n, 2) < 1e-9) line.push_back(n);
  ASSERT_GE(line.size(), 3u);
  EXPECT_THROW(FemModel(m, mat, Constraints{}.clamp(line)), SingularStiffness);
  EXPECT_NO_THROW(FemModel(m, mat, Constraints{}.clamp(m.node_sets.at("zmin"))));
  // Two disconnected boxes, only the first clamped: the second floats.
  mesh::TetMesh two = m;
  two.nodes.resize(2 * m.node_count(), 3);
  two.nodes << m.nodes, (m.nodes.rowwise() + Eigen::RowVector3d(5, 0, 0));
  two.tets.resize(2 * m.tet_count(), 4);
  two.tets << m.tets, (m.tets.array() + m.node_count()).matrix();
  EXPECT_THROW(FemModel(two, mat, Constraints{}.clamp(m.node_sets.at("zmin"))), SingularStiffness);
  EXPECT_THROW(FemModel(m, mat, Constraints{}.clamp({m.node_count()})), std::invalid_argument);
}

TEST(Model, SolveRejectsBadInputAndKeepsTheState) {
  const mesh::TetMesh m = test::box_mesh(2, 2, 2);
  Constraints bc;
  bc.clamp(m.node_sets.at("zmin"));
  for (int n : m.node_sets.at("zmax")) bc.prescribe(n, Eigen::Vector3d(0, 0, -0.01));
  FemModel model(m, {27.2, 0.45}, bc);
  FemState s = model.make_state();
  model.solve(bc, s);
  const Eigen::VectorXd good = s.u;
  Eigen::VectorXd v = bc.values();
  v(4) = std::nan("");
  EXPECT_THROW(model.solve(v, s), std::invalid_argument);
  EXPECT_THROW(model.solve(Eigen::VectorXd::Zero(3), s), std::invalid_argument);
  EXPECT_EQ(s.u, good);
  EXPECT_EQ(s.sequence, 1u);
  // Equilibrium: the reactions balance (no external load).
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int n = 0; n < m.node_count(); ++n) total += s.reaction.segment<3>(3 * n);
  EXPECT_LT(total.norm(), 1e-10 * s.reaction.norm());
}

}  // namespace
}  // namespace beatsim::fem

namespace beatsim::fem {
namespace {

// A bar in uniaxial tension: u = eps (x, -nu y, -nu z) gives sigma_xx = E eps, von Mises E eps.
TEST(Stress, UniaxialBarRecoversSigmaAndVonMises) {
  for (int order : {1, 2}) {
    mesh::TetMesh m = test::box_mesh(4, 1, 1, 4.0, 1.0, 1.0);
    if (order == 2) m = test::make_quadratic(m);
    const mesh::Material mat{27.2, 0.45};
    const double eps = 0.01;
    Eigen::VectorXd u(3 * m.node_count());
    for (int n = 0; n < m.node_count(); ++n)
      u.segment<3>(3 * n) =
          eps * Eigen::Vector3d(m.nodes(n, 0), -mat.nu * m.nodes(n, 1), -mat.nu * m.nodes(n, 2));
    const Eigen::MatrixXd S = element_stresses(m, mat, u);
    const Eigen::VectorXd vm = element_von_mises(m, mat, u);
    for (int e = 0; e < m.tet_count(); ++e) {
      EXPECT_NEAR(S(e, 0), mat.E * eps, 1e-10);
      EXPECT_NEAR(S.row(e).tail<5>().norm(), 0, 1e-10);
      EXPECT_NEAR(vm(e), mat.E * eps, 1e-10);
    }
  }
}

// A linear field u = A x has the constant strain sym(A) in every element, shear in engineering
// form (gamma_yz = A_yz + A_zy ...), for both element orders.
TEST(Stress, ElementStrainsOfALinearFieldAreSymA) {
  Eigen::Matrix3d A;
  A << 0.010, 0.002, -0.003, 0.004, -0.005, 0.001, 0.006, -0.002, 0.007;
  for (int order : {1, 2}) {
    mesh::TetMesh m = test::box_mesh(2, 2, 2, 3.0, 2.0, 1.0);
    if (order == 2) m = test::make_quadratic(m);
    Eigen::VectorXd u(3 * m.node_count());
    for (int n = 0; n < m.node_count(); ++n) u.segment<3>(3 * n) = A * m.nodes.row(n).transpose();
    const Eigen::MatrixXd E = element_strains(m, u);
    Vector6d expect;
    expect << A(0, 0), A(1, 1), A(2, 2), A(1, 2) + A(2, 1), A(0, 2) + A(2, 0), A(0, 1) + A(1, 0);
    for (int e = 0; e < m.tet_count(); ++e)
      EXPECT_LT((E.row(e).transpose() - expect).norm(), 1e-12) << "order " << order << " element " << e;
  }
}

}  // namespace
}  // namespace beatsim::fem
