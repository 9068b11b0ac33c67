#pragma once
/// @file
/// `torsomorph phantom --seed N --out DIR [named spine values] [--cohort K]`: virtual
/// patients with ground truth (experiments/studies/phantom.h). One patient: DIR/case.json
/// and DIR/truth/; a cohort: DIR/P001.. (seeds N..N+K-1) and DIR/cohort.csv.

#include <filesystem>

#include "core/output_dir.h"
#include "experiments/studies/phantom.h"

namespace torsomorph {

struct PhantomOptions {
  PhantomSpec spec;
  std::filesystem::path out;
  int cohort = 0;  ///< 0: one patient in DIR itself
  int jobs = 0;    ///< phantoms built at a time; 0: the machine's cores
  bool quiet = false;
};

/// Writes a phantom's case.json and truth/ (metrics.json, phantom.json, model.pvd and its
/// files, view.py) into `out` under `prefix` (a cohort's "P001/").
void write_phantom(const Phantom& p, const OutputDir& out, const std::string& prefix = "");

/// Returns the exit code: 0, or 2 for named values no spine of the design can reproduce.
int run_phantom_command(const PhantomOptions& options);

}  // namespace torsomorph
