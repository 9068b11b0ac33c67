#pragma once
/// @file
/// `torsomorph sweep CASES... --set KEY=v1,v2,... [--set ...] --out DIR`: every case fitted
/// at every point of the full grid, one template for all; DIR/results.csv and one SVG plot
/// per swept key.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiments/fit/fit_params.h"

namespace torsomorph {

struct SweepOptions {
  std::vector<std::filesystem::path> cases;
  std::vector<std::string> sets;  ///< KEY=v1,v2,...
  std::filesystem::path out;
  std::optional<std::filesystem::path> params_file;
  FitParams params;
  std::string resolution = "default";
  bool soft_tissue = true;
  int jobs = 0;  ///< fits at a time; 0: the machine's cores
  bool quiet = false;
};

/// Reads and checks every case, every --set key and value and --out before the first fit;
/// returns the exit code (0 when every fit converged, 3 otherwise; the files are written
/// in both cases and say which did not).
int run_sweep_command(const SweepOptions& options);

}  // namespace torsomorph
