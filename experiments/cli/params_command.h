#pragma once
/// @file
/// `torsomorph params`: the default fit parameters as JSON, the file `fit --params` reads.

namespace torsomorph {

int run_params();

}  // namespace torsomorph
