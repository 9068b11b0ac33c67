#pragma once
/// @file
/// `torsomorph demo`: the spine chain pulled into a right thoracic scoliosis.

#include <filesystem>

namespace torsomorph {

struct DemoOptions {
  double apex_rotation_weight = 1e12;  ///< [N m/rad], the paper's apex weight
  double joint_stiffness_scale = 1.0;  ///< multiplies every Table 2 stiffness
  int max_iterations = 100;            ///< Newton iteration budget
  bool quiet = false;
};

/// Solves the demo and writes poses.csv, convergence.csv, report.json, frontal.svg and
/// sagittal.svg into `out` (atomically). Returns the process exit code: 0, or 3 when the
/// solve did not converge (then the folder is named `<out>.not-converged`).
int run_demo(const std::filesystem::path& out, const DemoOptions& options);

}  // namespace torsomorph
