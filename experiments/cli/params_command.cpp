#include "experiments/cli/params_command.h"

#include <cstdio>

#include "experiments/fit/fit_params.h"

namespace torsomorph {

int run_params() {
  std::printf("%s\n", to_json(FitParams{}).dump(2).c_str());
  return 0;
}

}  // namespace torsomorph
