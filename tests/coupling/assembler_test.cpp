#include "coupling/assembler.h"

#include <gtest/gtest.h>

#include "tests/fixtures/random_system.h"

namespace torsomorph {
namespace {

TEST(SparseAssembler, MatchesTheSummedDenseHessianAndReusesThePattern) {
  RandomSystem s = make_random_system(30, 15, 0.3, 5);
  Configuration q = s.rest;
  for (int b = 0; b < q.num_bodies(); ++b) q.body(b).t += Eigen::Vector3d(0.001 * b, 0.0, -0.002);
  const EnergyList energies = {&s.joints, &s.targets};
  SparseAssembler a;
  for (PsdProjection p : {PsdProjection::kNone, PsdProjection::kClamp}) {
    const bool rebuilt = a.assemble(energies, q, p);
    EXPECT_EQ(rebuilt, p == PsdProjection::kNone) << "pattern is built once";
    const Eigen::MatrixXd expected = s.joints.hessian_dense(q, p) + s.targets.hessian_dense(q, p);
    EXPECT_LT((a.dense() - expected).norm(), 1e-12 * expected.norm());
  }
  // Only upper-triangle entries, sorted, diagonal present.
  const SymmetricPattern& pat = a.pattern();
  for (int c = 0; c < pat.n; ++c) {
    for (int k = pat.col_ptr[static_cast<size_t>(c)]; k < pat.col_ptr[static_cast<size_t>(c) + 1]; ++k) {
      EXPECT_LE(pat.row_idx[static_cast<size_t>(k)], c);
      if (k > pat.col_ptr[static_cast<size_t>(c)]) {
        EXPECT_LT(pat.row_idx[static_cast<size_t>(k) - 1], pat.row_idx[static_cast<size_t>(k)]);
      }
    }
    EXPECT_EQ(pat.row_idx[static_cast<size_t>(pat.diagonal[static_cast<size_t>(c)])], c);
  }
}

TEST(SparseAssembler, RebuildsWhenTheBlockSequenceChanges) {
  RandomSystem s = make_random_system(10, 0, 0.2, 6);
  const EnergyList energies = {&s.joints, &s.targets};
  SparseAssembler a;
  a.assemble(energies, s.rest, PsdProjection::kNone);
  s.targets.add("extra", Frame{3, Pose{}}, s.rest.body(7), TargetWeights{Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()});
  EXPECT_TRUE(a.assemble(energies, s.rest, PsdProjection::kNone));
  const Eigen::MatrixXd expected =
      s.joints.hessian_dense(s.rest, PsdProjection::kNone) + s.targets.hessian_dense(s.rest, PsdProjection::kNone);
  EXPECT_LT((a.dense() - expected).norm(), 1e-12 * expected.norm());
}

TEST(SparseAssembler, TotalsSumTheTerms) {
  RandomSystem s = make_random_system(8, 2, 0.5, 7);
  Configuration q = s.rest;
  q.body(2).t.x() += 0.01;
  const EnergyList energies = {&s.joints, &s.targets};
  EXPECT_DOUBLE_EQ(total_value(energies, q), s.joints.value(q) + s.targets.value(q));
  EXPECT_LT((total_gradient(energies, q) - s.joints.gradient(q) - s.targets.gradient(q)).norm(), 1e-12);
}

}  // namespace
}  // namespace torsomorph
