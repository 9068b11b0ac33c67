// torsomorph.Params: the fit's parameters as typed, editable Python objects in the layout of
// the params file (`torsomorph params`). Every attribute reads and writes the file's JSON
// through the library's reader, so a value is checked as in a --params file, the moment it
// is set: a bad one raises InputError with its JSON path and leaves the parameters as they were.

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>


#include "core/errors.h"
#include "core/output_dir.h"
#include "python/bindings.h"

namespace torsomorph::python {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kParamsName = "<params>";  // the "file" of an InputError raised by a setter

// A section of the parameters: the JSON object at `at` of the shared parameters.
struct Node {
  std::shared_ptr<FitParams> root;
  json::json_pointer at;
};
// One C++ type per Python class.
template <int Kind>
struct Section : Node {};
enum Kind { kWeights, kWeightRow, kTargets, kJoints, kSegmentScale, kMaterials, kMaterial, kContact, kSolver };

// "weights.apex.translation_N_per_m" for /weights/apex/translation_N_per_m.
std::string dotted(const json::json_pointer& p) {
  std::string s = p.to_string();
  if (!s.empty()) s.erase(0, 1);
  for (char& c : s) {
    if (c == '/') c = '.';
  }
  return s;
}

py::object get(const Node& n, const std::string& key) {
  const json j = to_json(*n.root).at(n.at / key);
  py::object o = to_python(j);
  if (j.is_array()) return py::tuple(o);
  return o;
}

void set(const Node& n, const std::string& key, const py::handle& value) {
  const json::json_pointer at = n.at / key;
  json j = to_json(*n.root);
  j[at] = to_json_value(value, kParamsName, dotted(at));
  *n.root = fit_params_from_json(j, kParamsName);  // checked as a file, assigned only when good
}

std::string repr(const char* name, const Node& n) { return std::string(name) + "(" + to_json(*n.root).at(n.at).dump() + ")"; }

template <int K>
using Class = py::class_<Section<K>>;

template <int K>
Class<K> section(py::module_& m, const char* name, const char* doc) {
  Class<K> c(m, name, doc);
  c.def("__repr__", [name](const Section<K>& s) { return repr(name, s); });
  c.def("to_dict", [](const Section<K>& s) { return to_python(to_json(*s.root).at(s.at)); }, "This section as a dict of the params-file layout.");
  return c;
}

// An attribute holding a value (a number, a flag, a text, or a triple as a tuple).
template <int K>
void value(Class<K>& c, const char* key, const char* doc) {
  const std::string k = key;
  c.def_property(key, [k](const Section<K>& s) { return get(s, k); }, [k](const Section<K>& s, const py::object& v) { set(s, k, v); }, doc);
}

const Node& node_of(const Node& n) { return n; }
Node node_of(const PyParams& p) { return Node{p.p, json::json_pointer()}; }

// An attribute holding a sub-section.
template <int Sub, class Owner>
void sub(Owner& c, const char* key, const char* doc) {
  using T = typename Owner::type;
  const std::string k = key;
  c.def_property_readonly(key, [k](const T& s) {
    const Node n = node_of(s);
    return Section<Sub>{{n.root, n.at / k}};
  }, doc);
}

}  // namespace

FitParams params_or_default(const PyParams* params) { return params ? *params->p : FitParams{}; }

void bind_params(py::module_& m) {
  auto row = section<kWeightRow>(m, "WeightRow", "Target spring weights of one vertebra role, per axis of the vertebra's frame.");
  value(row, "translation_N_per_m", "(x, y, z) weights of the position [N/m], each in [0, 1e15].");
  value(row, "rotation_Nm_per_rad", "(x, y, z) weights of the orientation [N m/rad], each in [0, 1e15].");

  auto weights = section<kWeights>(m, "Weights", "Target weights by role (docs/fit.md, Table 1 of the method).");
  sub<kWeightRow>(weights, "apex", "The apical vertebrae of curves of at least apex_min_cobb_deg.");
  sub<kWeightRow>(weights, "apex_neighbour", "The vertebrae next to an apex.");
  sub<kWeightRow>(weights, "upper_thoracic", "T1..T6 (but apices and their neighbours).");
  sub<kWeightRow>(weights, "other", "Every other annotated vertebra.");
  sub<kWeightRow>(weights, "pelvis", "S1 position and the lateral rotation of the iliac crests.");
  value(weights, "apex_min_cobb_deg", "Curves below this Cobb angle get no apex weights [deg], in [0, 90].");

  auto targets = section<kTargets>(m, "Targets", "What the targets assume where the radiographs are silent.");
  value(targets, "apical_rotation_per_cobb", "Apical axial rotation per degree of Cobb angle, in [0, 1.5] (0.52: the method's).");

  auto scale = section<kSegmentScale>(m, "SegmentScale", "Factors on a joint segment's stiffness per axis.");
  value(scale, "translation", "(x, y, z) factors on the translation stiffness, each in [1e-6, 1e6].");
  value(scale, "rotation", "(x, y, z) factors on the rotation stiffness, each in [1e-6, 1e6].");

  auto joints = section<kJoints>(m, "Joints", "The joints' stiffness: one factor on all, and factors per segment and axis.");
  value(joints, "stiffness_scale", "Factor on every joint's stiffness, in [1e-6, 1e6].");
  joints.def_property_readonly("segment_scales", [](const Section<kJoints>& s) {
        py::dict d;
        for (const auto& [segment, k] : s.root->joint_segment_scales) {
          d[py::str(segment)] = Section<kSegmentScale>{{s.root, s.at / "segment_scales" / segment}};
        }
        return d;
      }, "{segment: SegmentScale} for thoracic, lumbar, lumbosacral, costovertebral, costotransverse, costal_cartilage; "
         "edit the SegmentScale objects (the dict itself is a new one each time).");

  auto material = section<kMaterial>(m, "Material", "A linear elastic material of the finite-element tissue.");
  value(material, "youngs_modulus_Pa", "Young's modulus [Pa], in [1e-3, 1e12].");
  value(material, "poisson_ratio", "Poisson's ratio, in [-0.999, 0.4999].");

  auto materials = section<kMaterials>(m, "Materials", "The tissue regions' materials.");
  sub<kMaterial>(materials, "soft_tissue", "Soft tissue between skin and bones.");
  sub<kMaterial>(materials, "costal_cartilage", "Costal cartilage (a stiffer region of the tissue mesh).");
  sub<kMaterial>(materials, "thoracic_cavity", "The thoracic cavity's filling.");

  auto contact = section<kContact>(m, "Contact", "Contact between bones that can meet (docs/fit.md).");
  value(contact, "enabled", "Whether the fit keeps the bones' surfaces apart (bool).");
  value(contact, "activation_distance_mm", "Distance at which the barrier starts [mm], in [0.1, 20].");
  value(contact, "stiffness", "Barrier stiffness kappa [J/m^4], in [1, 1e14].");

  auto solver = section<kSolver>(m, "Solver", "The projected Newton solver's options.");
  value(solver, "max_iterations", "Newton iterations at most (int, 0..10000).");
  value(solver, "energy_tolerance", "Relative decrease below which the fit has converged, in [0, 1].");
  value(solver, "step_tolerance", "Step length below which the fit has converged (relative), in [0, 1].");
  value(solver, "hessian", "\"adaptive\", \"exact\" or \"projected\".");
  value(solver, "projection", "\"clamp\" (negative eigenvalues to zero) or \"abs\" (to their absolute values).");

  py::class_<PyParams> params(m, "Params",
                              "The fit's parameters (docs/fit.md), in the layout of the params file: weights, targets, joints, "
                              "materials, contact, solver. Attributes are typed and editable; a value is checked when it is set "
                              "(InputError with its JSON path; the parameters stay as they were).");
  params.def(py::init<>(), "The defaults.");
  sub<kWeights>(params, "weights", "Target weights by role.");
  sub<kTargets>(params, "targets", "What the targets assume.");
  sub<kJoints>(params, "joints", "Joint stiffness factors.");
  sub<kMaterials>(params, "materials", "Tissue materials.");
  sub<kContact>(params, "contact", "Bone contact.");
  sub<kSolver>(params, "solver", "Solver options.");
  params
      .def("to_dict", [](const PyParams& p) { return to_python(to_json(*p.p)); }, "As a dict in the params-file layout.")
      .def_static("from_dict", [](const py::dict& d, const std::string& name) {
            return PyParams{std::make_shared<FitParams>(fit_params_from_json(to_json_value(d, name), name))};
          }, py::arg("d"), py::arg("name") = "<dict>",
          "Parameters from a dict in the params-file layout (any subset of keys) over the defaults; errors raise InputError "
          "naming `name` and the JSON path.")
      .def("write", [](const PyParams& p, const fs::path& path, bool overwrite) {
            write_file_atomically(path, to_json(*p.p).dump(2) + "\n", overwrite, "path");
          }, py::arg("path"), py::arg("overwrite") = false,
           "Writes the params file (read back by read_params and `torsomorph fit --params`) atomically; an existing file "
           "is replaced only with overwrite=True (else InputError).")
      .def("copy", [](const PyParams& p) { return PyParams{std::make_shared<FitParams>(*p.p)}; }, "An independent copy.")
      .def("__copy__", [](const PyParams& p) { return PyParams{std::make_shared<FitParams>(*p.p)}; })
      .def("__deepcopy__", [](const PyParams& p, const py::dict&) { return PyParams{std::make_shared<FitParams>(*p.p)}; }, py::arg("memo"))
      .def("__eq__", [](const PyParams& a, const PyParams& b) { return to_json(*a.p) == to_json(*b.p); }, py::is_operator())
      .def("__repr__", [](const PyParams& p) { return "Params(" + to_json(*p.p).dump() + ")"; });

  m.def("default_params", [] { return PyParams{}; }, "The default fit parameters (`torsomorph params`).");
  m.def("read_params", [](const fs::path& path) { return PyParams{std::make_shared<FitParams>(read_fit_params(path))}; }, py::arg("path"),
        "Reads a params file over the defaults; errors raise InputError with the file and JSON path.");
}

}  // namespace torsomorph::python
