#pragma once
// What the Python module's translation units share: JSON between C++ and Python, the
// module's wrappers of cases, templates and parameters, and tables.

#include <pybind11/pybind11.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anatomy/torso_template.h"
#include "experiments/case/case_file.h"
#include "experiments/fit/fit_params.h"
#include "experiments/metrics/metrics.h"
#include "experiments/output/fit_output.h"
#include "experiments/studies/reference.h"

namespace torsomorph::python {

namespace py = pybind11;

/// JSON text to Python objects through the standard json module (exact for every value a case
/// or parameter file can hold).
py::object loads(const std::string& text);
py::object to_python(const nlohmann::json& j);
/// A Python object (dicts, lists, numbers, strings, NumPy scalars and arrays) as JSON text;
/// a value JSON cannot hold (NaN, infinity, an object of another type) is an InputError
/// naming `file` and `location`.
std::string json_text(const py::handle& o, const std::string& file, const std::string& location = "");
/// The same, parsed by the library's reader (duplicate keys and depth checked).
nlohmann::json to_json_value(const py::handle& o, const std::string& file, const std::string& location = "");

/// A patient case with the JSON it was read from (to_dict gives that back).
struct PyCase {
  CaseFile file;
  std::string text;
};

/// A template and where it came from (for the result folder's provenance).
struct PyTemplate {
  std::shared_ptr<const TorsoTemplate> tpl;
  FitSources sources;
};
PyTemplate builtin_template(const TemplateParameters& parameters, bool soft_tissue);

/// The fit parameters of Python: every object that edits them shares them.
struct PyParams {
  std::shared_ptr<FitParams> p = std::make_shared<FitParams>();
};
/// The parameters a study runs with: the defaults for None.
FitParams params_or_default(const PyParams* params);

/// Results as Python values: metrics by name, curves as dicts, bone names and frames as an
/// (n, 4, 4) array of homogeneous transforms (translations in mm).
py::dict metric_dict(const std::map<std::string, double>& values);
py::list curves_list(const Metrics& metrics);
std::vector<std::string> bone_names(const std::vector<TemplateBone>& bones);
py::object bone_poses(const std::vector<TemplateBone>& bones);

/// Rows as a pandas DataFrame when pandas is there, else as the list of dicts.
py::object table(const py::list& rows);

/// The cases of a study: case files (with truth/ beside a phantom's) and Phantom objects.
std::vector<ReferencedCase> referenced_cases(const py::iterable& cases);

void bind_params(py::module_& m);
void bind_studies(py::module_& m);

}  // namespace torsomorph::python
