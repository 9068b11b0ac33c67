#pragma once
/// @file
/// Solver reports as JSON.

#include <nlohmann/json.hpp>

#include "coupling/newton_solver.h"

namespace torsomorph {

nlohmann::json to_json(const NewtonReport& report);
nlohmann::json to_json(const NewtonOptions& options);

}  // namespace torsomorph
