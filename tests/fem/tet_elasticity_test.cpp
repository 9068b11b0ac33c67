#include "fem/tet_elasticity.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "core/psd.h"
#include "fem/stable_neo_hookean.h"
#include "fem/tet_geometry.h"
#include "tests/test_util.h"

namespace torsomorph {
namespace {

// A star patch: four outer nodes of a tetrahedron and one interior node, four elements.
TetMesh star_patch() {
  TetMesh m;
  m.nodes.resize(3, 5);
  m.nodes.col(0) = Eigen::Vector3d(0.01, 0.012, 0.009);  // interior
  m.nodes.col(1) = Eigen::Vector3d(0, 0, 0);
  m.nodes.col(2) = Eigen::Vector3d(0.05, 0, 0);
  m.nodes.col(3) = Eigen::Vector3d(0, 0.05, 0);
  m.nodes.col(4) = Eigen::Vector3d(0, 0, 0.05);
  m.tets.resize(4, 4);
  m.tets.col(0) = Eigen::Vector4i(0, 2, 3, 4);
  m.tets.col(1) = Eigen::Vector4i(1, 0, 3, 4);
  m.tets.col(2) = Eigen::Vector4i(1, 2, 0, 4);
  m.tets.col(3) = Eigen::Vector4i(1, 2, 3, 0);
  m.region = Eigen::VectorXi::Zero(4);
  return m;
}

TetElasticity star(std::vector<Material> mats = {Material::soft_tissue()}) { return TetElasticity(star_patch(), mats); }

TEST(TetElasticity, ElementDerivativesMatchFiniteDifferencesIncludingInvertedElements) {
  const TetElasticity fem = star();
  test::Random rnd(81);
  const double h = 1e-8;
  for (int k = 0; k < 8; ++k) {
    const int e = k % 4;
    Matrix3x4d x = fem.gather(e, fem.mesh().nodes);
    for (int a = 0; a < 4; ++a) x.col(a) += rnd.vector(0.01);
    const bool invert = k % 2 == 1;
    if (invert) {  // reflect node 3 through the plane of the other three
      const Eigen::Vector3d n = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0)).normalized();
      x.col(3) -= 2.0 * (x.col(3) - x.col(0)).dot(n) * n;
    }
    ASSERT_EQ(fem.deformation_gradient(e, x).determinant() < 0.0, invert);
    Vector12d g;
    Matrix12d H;
    const double E = fem.derivatives(e, x, g, &H, PsdProjection::kNone);
    EXPECT_NEAR(E, fem.energy(e, x), 1e-15 * std::abs(E) + 1e-300);
    ASSERT_GT(g.norm(), 0.0);
    Vector12d g_fd;
    Matrix12d H_fd;
    for (int i = 0; i < 12; ++i) {
      Matrix3x4d xp = x, xm = x;
      xp.data()[i] += h;
      xm.data()[i] -= h;
      g_fd(i) = (fem.energy(e, xp) - fem.energy(e, xm)) / (2 * h);
      Vector12d gp, gm;
      fem.derivatives(e, xp, gp, nullptr, PsdProjection::kNone);
      fem.derivatives(e, xm, gm, nullptr, PsdProjection::kNone);
      H_fd.col(i) = (gp - gm) / (2 * h);
    }
    EXPECT_LT((g - g_fd).norm(), 1e-6 * g.norm()) << "element " << e << " J " << fem.deformation_gradient(e, x).determinant();
    EXPECT_LT((H - H_fd).norm(), 1e-6 * H.norm());
    Matrix12d Hp;
    fem.derivatives(e, x, g, &Hp, PsdProjection::kClamp);
    EXPECT_GE(min_eigenvalue(Hp), -1e-9 * Hp.norm());
  }
}

// The element forms B^T P and B^T dP/dF B block by block from the shape-function gradients;
// the dense map B of tet_deformation_gradient_map gives the same, projected or not.
TEST(TetElasticity, BlockwiseElementProductsEqualTheDenseMap) {
  const TetElasticity fem = star();
  const StableNeoHookean model(Material::soft_tissue());
  test::Random rnd(82);
  for (int k = 0; k < 8; ++k) {
    const int e = k % 4;
    const Matrix3x4d X = fem.gather(e, fem.mesh().nodes);
    Eigen::Matrix3d Dm;
    for (int c = 0; c < 3; ++c) Dm.col(c) = X.col(c + 1) - X.col(0);
    const Matrix9x12d B = tet_deformation_gradient_map(Dm.inverse());
    Matrix3x4d x = X;
    for (int a = 0; a < 4; ++a) x.col(a) += rnd.vector(0.015);
    const Eigen::Matrix3d F = fem.deformation_gradient(e, x);
    const Eigen::Matrix<double, 12, 1> xv = Eigen::Map<const Eigen::Matrix<double, 12, 1>>(x.data());
    const Eigen::Matrix<double, 9, 1> Fv = B * xv;
    EXPECT_LT((Fv - Eigen::Map<const Eigen::Matrix<double, 9, 1>>(F.data())).norm(), 1e-12 * F.norm());
    for (const PsdProjection p : {PsdProjection::kNone, PsdProjection::kClamp}) {
      Vector12d g;
      Matrix12d H;
      fem.derivatives(e, x, g, &H, p);
      const double V = fem.rest_volume(e);
      const Eigen::Matrix3d P = model.stress(F);
      const Vector12d g_dense = V * B.transpose() * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(P.data());
      const Matrix12d H_dense = V * B.transpose() * model.stress_derivative(F, p) * B;
      EXPECT_LT((g - g_dense).norm(), 1e-12 * g_dense.norm()) << to_string(p);
      EXPECT_LT((H - H_dense).norm(), 1e-12 * H_dense.norm()) << to_string(p);
    }
  }
}

TEST(TetElasticity, RestStateHasZeroEnergyAndGradient) {
  const TetElasticity fem = star();
  for (int e = 0; e < fem.num_elements(); ++e) {
    Vector12d g;
    // Round-off scale: rest volume times the modulus times machine precision.
    const double scale = fem.rest_volume(e) * Material::soft_tissue().youngs_modulus;
    EXPECT_NEAR(fem.derivatives(e, fem.gather(e, fem.mesh().nodes), g, nullptr, PsdProjection::kNone), 0.0,
                1e-12 * scale);
    EXPECT_LT(g.norm(), 1e-10 * scale / 0.05);
  }
}

TEST(TetElasticity, PatchTestAffineMotionGivesUniformStressAndNoInteriorForce) {
  const TetElasticity fem = star();
  Eigen::Matrix3d A;
  A << 1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.05;
  const Eigen::Vector3d c(0.3, -0.1, 0.2);
  const Eigen::Matrix3Xd x = (A * fem.mesh().nodes).colwise() + c;
  Eigen::Vector3d interior_force = Eigen::Vector3d::Zero();
  double reference_density = 0.0;
  for (int e = 0; e < fem.num_elements(); ++e) {
    const Matrix3x4d xe = fem.gather(e, x);
    EXPECT_LT((fem.deformation_gradient(e, xe) - A).norm(), 1e-12);
    const double psi = fem.energy_density(e, xe);
    if (e == 0) reference_density = psi;
    EXPECT_NEAR(psi, reference_density, 1e-9 * reference_density);
    Vector12d g;
    fem.derivatives(e, xe, g, nullptr, PsdProjection::kNone);
    for (int k = 0; k < 4; ++k) {
      if (fem.mesh().tets(k, e) == 0) interior_force += g.segment<3>(3 * k);
    }
  }
  EXPECT_GT(reference_density, 0.0);
  EXPECT_LT(interior_force.norm(), 1e-10);
}

TEST(TetElasticity, EnergyIsInvariantUnderRigidMotion) {
  const TetElasticity fem = star();
  test::Random rnd(82);
  Eigen::Matrix3Xd x = fem.mesh().nodes;
  for (int n = 0; n < x.cols(); ++n) x.col(n) += rnd.vector(0.005);
  const Pose M = rnd.pose(1.0);
  const Eigen::Matrix3Xd y = (M.R * x).colwise() + M.t;
  for (int e = 0; e < fem.num_elements(); ++e) {
    const double E = fem.energy(e, fem.gather(e, x));
    EXPECT_NEAR(fem.energy(e, fem.gather(e, y)), E, 1e-9 * E);
  }
}

TEST(TetElasticity, RegionsSelectTheirMaterial) {
  TetMesh m = star_patch();
  m.region(2) = 1;
  const TetElasticity fem(m, {Material::soft_tissue(), Material::costal_cartilage()});
  Eigen::Matrix3Xd x = 1.01 * fem.mesh().nodes;
  const double soft = fem.energy_density(0, fem.gather(0, x)), hard = fem.energy_density(2, fem.gather(2, x));
  // A uniform dilation loads the bulk modulus K = E / (3 (1 - 2 nu)).
  auto bulk = [](const Material& mat) { return mat.youngs_modulus / (3.0 * (1.0 - 2.0 * mat.poisson_ratio)); };
  const double expected = bulk(Material::costal_cartilage()) / bulk(Material::soft_tissue());
  EXPECT_NEAR(hard / soft, expected, 0.02 * expected);
}

TEST(TetElasticity, RejectsBadMeshesWithTheElementNamed) {
  TetMesh inverted = star_patch();
  std::swap(inverted.tets(0, 3), inverted.tets(1, 3));
  try {
    TetElasticity fem(inverted, {Material::soft_tissue()});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("element 3 has non-positive rest volume"), std::string::npos) << e.what();
  }
  TetMesh bad_region = star_patch();
  bad_region.region(1) = 4;
  EXPECT_THROW(TetElasticity(bad_region, {Material::soft_tissue()}), std::invalid_argument);
  TetMesh bad_node = star_patch();
  bad_node.tets(2, 0) = 17;
  EXPECT_THROW(TetElasticity(bad_node, {Material::soft_tissue()}), std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
