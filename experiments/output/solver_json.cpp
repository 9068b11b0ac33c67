#include "experiments/output/solver_json.h"

namespace torsomorph {

nlohmann::json to_json(const NewtonReport& r) {
  nlohmann::json j;
  j["converged"] = r.converged;
  j["status"] = r.status;
  j["iterations"] = r.iterations;
  j["unknowns"] = r.unknowns;
  j["hessian_nonzeros_upper"] = r.hessian_nonzeros;
  j["factor_nonzeros"] = r.factor_nonzeros;
  j["ordering"] = r.ordering;
  j["initial_energy_J"] = r.initial_energy;
  j["final_energy_J"] = r.final_energy;
  j["final_gradient_norm"] = r.final_gradient_norm;
  j["time_s"] = {{"total", r.time_total},         {"analysis", r.time_analysis},
                 {"assembly", r.time_assembly},   {"factorization", r.time_factorization},
                 {"solve", r.time_solve},         {"line_search", r.time_line_search}};
  nlohmann::json h = nlohmann::json::array();
  for (const NewtonIteration& it : r.history) {
    h.push_back({{"iteration", it.iteration},
                 {"energy_J", it.energy},
                 {"gradient_norm", it.gradient_norm},
                 {"decrement_J", it.decrement},
                 {"step", it.step},
                 {"max_translation_m", it.max_translation},
                 {"max_rotation_rad", it.max_rotation},
                 {"line_search_trials", it.line_search_trials},
                 {"shift", it.shift},
                 {"hessian", it.exact_hessian ? "exact" : "projected"}});
  }
  j["history"] = h;
  return j;
}

nlohmann::json to_json(const NewtonOptions& o) {
  return {{"max_iterations", o.max_iterations},
          {"energy_tolerance", o.energy_tolerance},
          {"energy_floor_J", o.energy_floor},
          {"step_tolerance", o.step_tolerance},
          {"length_scale_m", o.length_scale},
          {"hessian", to_string(o.hessian)},
          {"projection", to_string(o.projection)},
          {"armijo", o.armijo},
          {"backtrack", o.backtrack},
          {"max_line_search", o.max_line_search},
          {"max_rotation_step_rad", o.max_rotation_step}};
}

}  // namespace torsomorph
