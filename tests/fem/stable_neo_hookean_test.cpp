#include "fem/stable_neo_hookean.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "core/psd.h"
#include "core/so3.h"
#include "tests/test_util.h"

namespace torsomorph {
namespace {

Eigen::Matrix3d random_F(test::Random& rnd, bool inverted) {
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) F(i, j) += 0.4 * rnd.uniform();
  }
  if (inverted) F.col(0) = -F.col(0);
  return F;
}

const Material kTissue{"tissue", 1e4, 0.45};

TEST(StableNeoHookean, RestStateHasZeroEnergyAndStress) {
  const StableNeoHookean m(kTissue);
  EXPECT_NEAR(m.energy_density(Eigen::Matrix3d::Identity()), 0.0, 1e-12);
  EXPECT_LT(m.stress(Eigen::Matrix3d::Identity()).norm(), 1e-10);
}

TEST(StableNeoHookean, StressAndItsDerivativeMatchFiniteDifferencesIncludingInversion) {
  const StableNeoHookean m(kTissue);
  test::Random rnd(71);
  const double h = 1e-7;
  for (int k = 0; k < 12; ++k) {
    const bool inverted = k % 3 == 0;
    const Eigen::Matrix3d F = random_F(rnd, inverted);
    if (inverted) {
      ASSERT_LT(F.determinant(), 0.0);
    }
    const Eigen::Matrix3d P = m.stress(F);
    ASSERT_GT(P.norm(), 0.0);
    Eigen::Matrix3d P_fd;
    Matrix9d dP_fd;
    for (int i = 0; i < 9; ++i) {
      Eigen::Matrix3d dF = Eigen::Matrix3d::Zero();
      dF.data()[i] = h;
      P_fd.data()[i] = (m.energy_density(F + dF) - m.energy_density(F - dF)) / (2 * h);
      const Eigen::Matrix3d dP = (m.stress(F + dF) - m.stress(F - dF)) / (2 * h);
      dP_fd.col(i) = Eigen::Map<const Vector9d>(dP.data());
    }
    EXPECT_LT((P - P_fd).norm(), 1e-6 * P.norm()) << "inverted " << inverted;
    const Matrix9d dP = m.stress_derivative(F);
    EXPECT_LT((dP - dP_fd).norm(), 1e-6 * dP.norm()) << "inverted " << inverted;
    EXPECT_LT((dP - dP.transpose()).norm(), 1e-12 * dP.norm());
  }
}

// The analytic eigensystem projects as an eigen-decomposition of the 9 x 9 matrix does, on
// stretched, compressed, sheared, inverted, nearly flat and rotated rest states, where its
// eigenvalues are negative (an unprojected matrix that is already PSD comes back unchanged).
TEST(StableNeoHookean, AnalyticProjectionEqualsTheNumericalOne) {
  const StableNeoHookean m(kTissue);
  test::Random rnd(73);
  std::vector<Eigen::Matrix3d> Fs;
  for (int k = 0; k < 40; ++k) {
    Eigen::Matrix3d F = random_F(rnd, k % 4 == 0);
    if (k % 5 == 1) F *= 0.3 + 2.0 * std::abs(rnd.uniform());  // strong compression or stretch
    Fs.push_back(rnd.rotation() * F);
  }
  Eigen::Matrix3d flat = Eigen::Matrix3d::Identity();
  flat(2, 2) = 1e-4;
  Fs.push_back(flat);
  Fs.push_back(rnd.rotation());
  Eigen::Matrix3d equal = 0.8 * rnd.rotation();  // three equal singular values
  Fs.push_back(equal);
  int indefinite = 0;
  for (const Eigen::Matrix3d& F : Fs) {
    const Matrix9d exact = m.stress_derivative(F);
    EXPECT_EQ(m.stress_derivative(F, PsdProjection::kNone), exact);
    if (min_eigenvalue(exact) < -1e-9 * exact.norm()) ++indefinite;
    for (const PsdProjection p : {PsdProjection::kClamp, PsdProjection::kAbs}) {
      Matrix9d numeric = exact;
      project_psd(numeric, p);
      const Matrix9d analytic = m.stress_derivative(F, p);
      EXPECT_LT((analytic - numeric).norm(), 1e-9 * exact.norm()) << to_string(p) << " F =\n" << F;
      EXPECT_GT(min_eigenvalue(analytic), -1e-9 * exact.norm());
      EXPECT_LT((analytic - analytic.transpose()).norm(), 1e-12 * exact.norm());
    }
  }
  EXPECT_GT(indefinite, 10) << "the test must exercise negative eigenvalues";
}

TEST(StableNeoHookean, SmallStrainResponseIsLinearElasticityWithTheGivenConstants) {
  const StableNeoHookean m(kTissue);
  const double mu = kTissue.lame_mu(), lambda = kTissue.lame_lambda();
  const Matrix9d C = m.stress_derivative(Eigen::Matrix3d::Identity());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const double expected = lambda * (i == j) * (k == l) + mu * ((i == k) * (j == l) + (i == l) * (j == k));
          EXPECT_NEAR(C(3 * j + i, 3 * l + k), expected, 1e-9 * lambda) << i << j << k << l;
        }
}

TEST(StableNeoHookean, EnergyIsInvariantUnderRotation) {
  const StableNeoHookean m(kTissue);
  test::Random rnd(72);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix3d F = random_F(rnd, k % 2 == 0), R = rnd.rotation();
    EXPECT_NEAR(m.energy_density(R * F), m.energy_density(F), 1e-10 * std::abs(m.energy_density(F)));
    EXPECT_NEAR(m.energy_density(R), 0.0, 1e-9) << "rigid rotations are stress free";
  }
}

TEST(StableNeoHookean, InvertedElementsAreFiniteAndPushedBack) {
  const StableNeoHookean m(kTissue);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(2, 2) = -0.5;  // flattened through itself
  EXPECT_TRUE(std::isfinite(m.energy_density(F)));
  EXPECT_GT(m.energy_density(F), m.energy_density(Eigen::Matrix3d::Identity()));
  // Stress resists further compression along z: P_zz < 0 means d psi / dF_zz < 0.
  EXPECT_LT(m.stress(F)(2, 2), 0.0);
}

TEST(Material, LameParametersAndValidation) {
  const Material m{"x", 3e4, 0.25};
  EXPECT_NEAR(m.lame_mu(), 1.2e4, 1e-9);
  EXPECT_NEAR(m.lame_lambda(), 1.2e4, 1e-9);
  try {
    Material{"fat", 1e3, 0.5}.validate();
    FAIL() << "nu = 0.5 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("material 'fat': Poisson's ratio must be in (-1, 0.5)"), std::string::npos);
  }
  EXPECT_THROW((Material{"m", -1.0, 0.3}.validate()), std::invalid_argument);
  EXPECT_NO_THROW(Material::soft_tissue().validate());
  EXPECT_NO_THROW(Material::costal_cartilage().validate());
}

}  // namespace
}  // namespace torsomorph
