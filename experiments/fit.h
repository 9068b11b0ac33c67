#pragma once
/// @file
/// `torsomorph fit CASE --out DIR`: the template morphed onto a patient's annotated spine
/// (paper sections 2.3 to 3.4).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "experiments/fit_params.h"

namespace torsomorph {

struct FitOptions {
  std::filesystem::path case_file;
  std::filesystem::path out;
  std::optional<std::filesystem::path> template_dir;  ///< custom template; default: built in
  std::string resolution = "default";                  ///< of the built-in template
  bool soft_tissue = true;
  FitParams params;
  std::optional<std::filesystem::path> params_file;  ///< where `params` came from (never overwritten)
  bool quiet = false;
};

/// Suffix of the result folder of a solve that did not converge.
inline constexpr const char* kNotConvergedSuffix = ".not-converged";

/// Runs the whole fit and writes its folder. Returns the process exit code: 0 converged,
/// 3 not converged (result written only under `<out>.not-converged`). Bad input throws
/// InputError before any work starts, an unusable `out` likewise (see OutputDir).
int run_fit(const FitOptions& options);

}  // namespace torsomorph
