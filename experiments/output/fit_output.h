#pragma once
/// @file
/// A fit's result folder: model.pvd (bones, tissue, targets, joints), metrics.json,
/// report.md, frontal.svg, sagittal.svg and convergence.csv.

#include <filesystem>
#include <string>
#include <vector>

#include "core/output_dir.h"
#include "experiments/fit/fit.h"

namespace torsomorph {

/// Suffix of the result folder of a solve that did not converge.
inline constexpr const char* kNotConvergedSuffix = ".not-converged";

/// What a result folder says about where its inputs came from.
struct FitSources {
  std::string template_description; ///< "built-in default" or the template folder
  double template_s = 0.0;          ///< time to generate or read the template [s]
  std::string template_digest;      ///< content_digest of the template's record (provenance)
};

/// The sources of fits on the built-in template `tpl` of `resolution` (made in `template_s`).
FitSources built_in_sources(const TorsoTemplate& tpl, const std::string& resolution, double template_s = 0.0);

/// Writes model.pvd (bones, tissue, targets, joints), metrics.json, report.md,
/// frontal.svg, sagittal.svg and convergence.csv into `out` and commits it: to its
/// destination, or with kNotConvergedSuffix when the solve did not converge. Returns the
/// folder written.
std::filesystem::path write_fit_result(const FitResult& r, const FitSources& sources, OutputDir& out);

/// Folder names for `names` (case ids, grid points), one each and all different: '/', control
/// characters and a leading '.' become '_', names longer than 200 bytes are cut, and a name
/// met again gets "-2", "-3", ... appended.
std::vector<std::string> distinct_folder_names(const std::vector<std::string>& names);

/// A fit's result folder at `folder` inside the staging folder of a study's or a batch's
/// result (`fit CASE...`, `--keep-models`): written and committed like any fit's (its own
/// marker, `.not-converged` when the solve did not converge), so that it can be opened,
/// viewed and replaced on its own later. `case_file` is the fit's input (never written
/// over). Returns the folder written.
std::filesystem::path write_fit_result_into(const FitResult& r, const FitSources& sources, const std::filesystem::path& folder,
                                            const std::filesystem::path& case_file,
                                            const std::string& option = "--out");

}  // namespace torsomorph
