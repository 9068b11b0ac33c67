// The coupled solver end to end: TetGen block, embedded bones, target springs, VTU output.

#include "experiments/soft_block.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "coupling/newton_solver.h"
#include "experiments/model_output.h"

namespace torsomorph {
namespace {

TEST(SoftBlock, PulledBoneDragsTheOtherThroughTheTissueAndTheResultReadsBack) {
  SoftBlock b = make_soft_block(2e-6);
  ASSERT_GT(b.tissue->num_embedded_nodes(), 0);
  ASSERT_GT(b.tissue->num_free_nodes(), 0);
  Configuration q = b.rest;
  const EnergyList energies = {b.tissue.get(), &b.targets};
  EXPECT_LT(std::abs(b.tissue->value(q)), 1e-12);
  const NewtonReport r = newton_solve(energies, q);
  ASSERT_TRUE(r.converged) << r.status;
  for (size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_LE(r.history[k].energy, r.history[k - 1].energy * (1.0 + 1e-13)) << k;
  }
  const Eigen::Vector3d move_a = q.body(0).t - b.rest.body(0).t, move_b = q.body(1).t - b.rest.body(1).t;
  EXPECT_GT(move_a.x(), 0.005);
  EXPECT_GT(move_b.x(), 0.1 * move_a.x()) << "the second bone is dragged along";
  EXPECT_LT(move_b.x(), move_a.x()) << "but held back by its own spring";
  EXPECT_GT(b.tissue->value(q), 0.0);

  const std::filesystem::path file = std::filesystem::temp_directory_path() / "torsomorph_soft_block.vtu";
  write_vtu(file, tissue_grid(*b.tissue, q));
  const TetGrid g = read_vtu(file);
  EXPECT_EQ(g.points.cols(), b.volume.mesh.num_nodes());
  EXPECT_EQ(g.tets.cols(), b.volume.mesh.num_tets());
  for (const char* name : {"displacement", "bone"}) {
    ASSERT_NE(g.point_field(name), nullptr) << name;
    EXPECT_EQ(g.point_field(name)->count(), b.volume.mesh.num_nodes());
  }
  for (const char* name : {"region", "strain_energy_density", "J"}) {
    ASSERT_NE(g.cell_field(name), nullptr) << name;
    EXPECT_EQ(g.cell_field(name)->count(), b.volume.mesh.num_tets());
  }
  EXPECT_EQ(g.point_field("displacement")->components(), 3);
  // Nodes embedded in bone A moved with it, in millimetres.
  for (int n = 0; n < b.volume.mesh.num_nodes(); ++n) {
    if (b.tissue->node_body(n) != 0) continue;
    const Eigen::Vector3d expected = 1e3 * (q.body(0).apply(b.rest.body(0).inverse().apply(b.volume.mesh.nodes.col(n))) -
                                            b.volume.mesh.nodes.col(n));
    EXPECT_LT((g.point_field("displacement")->values.col(n) - expected).norm(), 1e-9);
  }
  EXPECT_GT(g.cell_field("J")->values.minCoeff(), 0.0);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace torsomorph
