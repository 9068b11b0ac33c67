// The studies of the Python module: phantoms (virtual patients with a ground truth), the
// ablation and the sweep, each the library's study without the GIL, with its rows as a table.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>
#include <optional>
#include <stdexcept>

#include "anatomy/template_cache.h"
#include "core/errors.h"
#include "core/output_dir.h"
#include "core/parallel.h"
#include "experiments/cli/phantom_command.h"
#include "experiments/cli/sweep_command.h"
#include "experiments/studies/ablation.h"
#include "experiments/studies/phantom.h"
#include "experiments/studies/sweep.h"
#include "python/bindings.h"

namespace torsomorph::python {

namespace {

namespace fs = std::filesystem;

// Thrown by a study's observer once Python asked the study to stop.
struct Interrupted : std::exception {
  const char* what() const noexcept override { return "interrupted"; }
};

// Runs `work` on a thread of its own while this one checks every 0.1 s, with the GIL, for a
// Python signal (Ctrl-C): its KeyboardInterrupt sets `stop` (a study's observer then ends it
// at its next fit) and is raised once the work has returned. Without it a study that
// releases the GIL could not be interrupted.
void interruptible(std::atomic<bool>& stop, const std::function<void()>& work) {
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr error;
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(m);
    done = true;
    cv.notify_all();
  });
  bool interrupted = false;
  for (;;) {
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(m);
      if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
    }
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;  // the exception stays set until the work has stopped
      stop = true;
    }
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (PyErr_Occurred()) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
}

// An observer that ends the study once `stop` is set.
FitObserver stopper(const std::atomic<bool>& stop) {
  return [&stop](size_t, const FitResult&) {
    if (stop) throw Interrupted();
  };
}

// The grid as the command's --set KEY=v1,v2,... would give it, checked as the command checks
// it (keys, empty or non-finite value lists, one parameter named twice).
std::vector<SweepAxis> grid_axes(const std::map<std::string, std::vector<double>>& grid) {
  std::vector<std::string> texts;
  for (const auto& [key, values] : grid) {
    std::string t = key + "=";
    for (size_t i = 0; i < values.size(); ++i) {
      char b[40];
      std::snprintf(b, sizeof b, "%s%.17g", i ? "," : "", values[i]);
      t += b;
    }
    texts.push_back(t);
  }
  return parse_sweep_axes(texts);
}

struct PyPhantom {
  std::shared_ptr<const Phantom> p;
};

// The phantom's case as a Case of the module, named as the command writes it.
PyCase phantom_case(const Phantom& p) {
  PyCase c;
  c.text = p.case_json.dump(2) + "\n";
  c.file = parse_case(c.text, p.id + "/case.json");
  return c;
}

// Builds the phantoms of seeds seed..seed+count-1 from `spec`, `jobs` at a time, without the GIL.
std::vector<PyPhantom> make_phantoms(const PhantomSpec& spec, int count, int jobs) {
  std::vector<PyPhantom> out(static_cast<size_t>(count));
  std::vector<std::string> errors(static_cast<size_t>(count));
  std::atomic<bool> stop{false};
  interruptible(stop, [&] {
    parallel_for_each(count, jobs, [&](int i) {
      if (stop) throw Interrupted();
      PhantomSpec s = spec;
      s.seed = spec.seed + static_cast<std::uint64_t>(i);
      if (count > 1 && !spec.id.empty()) s.id = spec.id + "-" + std::to_string(i + 1);
      try {
        out[static_cast<size_t>(i)].p = std::make_shared<const Phantom>(make_phantom(s));
      } catch (const std::invalid_argument& e) {
        errors[static_cast<size_t>(i)] = e.what();
      }
    });
  });
  for (int i = 0; i < count; ++i) {
    if (!errors[static_cast<size_t>(i)].empty()) {
      throw InputError("phantom", "", "seed " + std::to_string(spec.seed + static_cast<std::uint64_t>(i)) + ": " + errors[static_cast<size_t>(i)]);
    }
  }
  return out;
}

// A spec from the keyword arguments of phantom() and cohort().
PhantomSpec phantom_spec(std::uint64_t seed, const std::string& id, const py::kwargs& named, const std::optional<std::string>& convex,
                         const std::string& resolution, bool all_levels, double noise_mm) {
  if (!is_printable_text(id)) throw InputError("phantom", "id", "must be printable text (no control characters), got \"" + printable(id) + "\"");
  if (convex && *convex != "left" && *convex != "right") throw InputError("phantom", "convex", "must be \"left\" or \"right\"");
  if (resolution != "coarse" && resolution != "default" && resolution != "fine") {
    throw InputError("phantom", "resolution", "must be \"coarse\", \"default\" or \"fine\"");
  }
  PhantomSpec s;
  s.seed = seed;
  s.id = id;
  s.convex = convex;
  s.resolution = resolution;
  s.all_levels = all_levels;
  s.noise_mm = noise_mm;
  for (const auto& [key, value] : named) {
    const std::string k = py::str(key);
    const auto& names = phantom_named_values();
    const auto n = std::find_if(names.begin(), names.end(), [&](const PhantomNamedValue& v) { return k == v.key; });
    if (n == names.end()) {
      std::string known;
      for (const PhantomNamedValue& v : names) {
        if (!known.empty()) known += ", ";
        known += v.key;
      }
      throw InputError("phantom", k, "is not a named value of a phantom (" + known + ")");
    }
    if (value.is_none()) continue;
    try {
      s.*(n->field) = value.cast<double>();
    } catch (const py::cast_error&) {
      throw InputError("phantom", k, "must be a number, got " + std::string(py::str(py::type::of(value).attr("__name__"))));
    }
  }
  return s;
}

py::dict phantom_row(const Phantom& p) {
  py::dict d;
  d["id"] = p.id;
  d["seed"] = p.spec.seed;
  d["age_years"] = p.anatomy.age_years;
  d["stature_mm"] = p.anatomy.stature_mm;
  d["rib_cage_width_mm"] = p.anatomy.rib_cage_width_mm;
  d["kyphosis_design_deg"] = p.anatomy.kyphosis_deg;
  d["lordosis_design_deg"] = p.anatomy.lordosis_deg;
  d["vertebra_scale"] = p.anatomy.vertebra_scale;
  d["soft_tissue_youngs_modulus_Pa"] = p.tissue_youngs_modulus;
  for (const auto& [name, value] : p.truth.values) d[py::str(name)] = value;
  return d;
}

ReferencedCase phantom_reference(const Phantom& p) {
  ReferencedCase c;
  c.input = phantom_case(p).file;
  c.reference = p.truth.values;
  c.reference_source = "truth";
  return c;
}

// The template of a study: the given one (which must have tissue when `tissue` says so) or the built-in one.
PyTemplate study_template(const PyTemplate* tpl, const std::string& resolution, bool tissue, const char* study) {
  if (tpl) {
    if (tissue && tpl->tpl->tissue.mesh.num_tets() == 0) {
      throw InputError(study, "template", "has no soft tissue; the " + std::string(study) + " needs a template with tissue");
    }
    return *tpl;
  }
  TemplateParameters tp;
  tp.resolution = resolution;
  return builtin_template(tp, tissue);
}

py::object run_py_ablation(const py::iterable& items, const PyParams* params, const PyTemplate* tpl, const std::string& resolution,
                           bool with_contact, int jobs) {
  const std::vector<ReferencedCase> cases = referenced_cases(items);
  if (cases.empty()) throw InputError("ablation", "cases", "no cases given");
  std::vector<AblationVariant> variants = {AblationVariant::kSoftTissue, AblationVariant::kNoTissue};
  if (with_contact) variants.push_back(AblationVariant::kSoftTissueContact);
  const FitParams p = params_or_default(params);
  std::vector<AblationRun> runs;
  std::atomic<bool> stop{false};
  interruptible(stop, [&] {
    const PyTemplate t = study_template(tpl, resolution, true, "ablation");
    runs = run_ablation(cases, *t.tpl, p, std::max(1, jobs), stopper(stop), variants);
  });
  py::list out;
  for (const AblationRun& r : runs) {
    const ReferencedCase& c = cases[static_cast<size_t>(r.case_index)];
    py::dict d;
    d["case"] = c.input.id;
    d["variant"] = variant_name(r.variant);
    d["converged"] = r.converged;
    d["status"] = r.status;
    d["iterations"] = r.iterations;
    d["solve_s"] = r.solve_s;
    int crossing = 0;
    for (const BoneContact& b : r.contacts) crossing += b.surfaces_cross && !b.at_rest && !b.articulation;
    d["crossing_pairs"] = crossing;
    d["rib_follow_apex"] = r.ribs.rib_follow_apex;
    d["rvad_apex_deg"] = r.ribs.rvad_apex_deg;
    d["rvad_apex_3d_deg"] = r.ribs.rvad_apex_3d_deg;
    d["gibbosity_deg"] = r.ribs.gibbosity_deg;
    for (const auto& [name, value] : r.metrics.values) d[py::str(name)] = value;
    for (const MetricComparison& m : compare_with_reference(r.metrics, c)) d[py::str("error_" + m.name)] = m.error();
    d["reference"] = c.reference_source;
    out.append(d);
  }
  return table(out);
}

py::object run_py_sweep(const py::iterable& items, const std::map<std::string, std::vector<double>>& grid, const PyParams* params,
                        const PyTemplate* tpl, bool soft_tissue, const std::string& resolution, int jobs, size_t max_fits) {
  const std::vector<ReferencedCase> cases = referenced_cases(items);
  if (cases.empty()) throw InputError("sweep", "cases", "no cases given");
  if (grid.empty()) throw InputError("sweep", "grid", "is empty: give {params key: [values]}");
  const std::vector<SweepAxis> axes = grid_axes(grid);
  const size_t points = sweep_points(axes);
  if (points > max_fits || cases.size() * points > max_fits) {
    throw InputError("sweep", "grid", "asks for " + std::to_string(cases.size()) + " cases x " + std::to_string(points) +
                                          " grid points, more fits than max_fits = " + std::to_string(max_fits) +
                                          ": check the value lists, or raise max_fits");
  }
  const FitParams p = params_or_default(params);
  std::vector<SweepRow> rows;
  std::atomic<bool> stop{false};
  interruptible(stop, [&] {
    const PyTemplate t = study_template(tpl, resolution, soft_tissue, "sweep");
    FitSettings s;
    s.soft_tissue = soft_tissue;
    rows = run_sweep(cases, *t.tpl, p, axes, s, std::max(1, jobs), 0, 1, stopper(stop));
  });
  py::list out;
  for (const SweepRow& r : rows) {
    py::dict d;
    d["case"] = cases[static_cast<size_t>(r.case_index)].input.id;
    for (size_t a = 0; a < axes.size(); ++a) d[py::str(axes[a].key)] = axes[a].values[static_cast<size_t>(r.point[a])];
    d["converged"] = r.converged;
    d["status"] = r.status;
    d["iterations"] = r.iterations;
    d["solve_s"] = r.solve_s;
    d["rib_follow"] = r.rib_follow;
    for (const auto& [name, value] : r.metrics.values) d[py::str(name)] = value;
    for (const MetricComparison& c : r.comparison) d[py::str("error_" + c.name)] = c.error();
    out.append(d);
  }
  return table(out);
}

constexpr const char* kNamedDoc =
    "Named spine values the truth must measure, as keywords (None or absent: drawn from the seed): mt_cobb_deg [5, 90], "
    "tll_cobb_deg [5, 90], kyphosis_deg [0, 80], lordosis_deg [0, 90], avt_thorax_mm [0, 120], avt_lumbar_mm [0, 120], "
    "plr_deg [0, 15], apical_rotation_ratio [0, 1].";

}  // namespace

std::vector<ReferencedCase> referenced_cases(const py::iterable& cases) {
  std::vector<ReferencedCase> out;
  const py::object path_like = py::module_::import("os").attr("PathLike");
  for (const py::handle& c : cases) {
    if (py::isinstance<PyPhantom>(c)) {
      out.push_back(phantom_reference(*c.cast<const PyPhantom&>().p));
    } else if (py::isinstance<py::str>(c) || py::isinstance(c, path_like)) {
      out.push_back(read_referenced_case(c.cast<fs::path>()));
    } else {
      throw py::type_error("cases[" + std::to_string(out.size()) + "]: a case file's path or a Phantom is needed, got a value of type " +
                           std::string(py::str(py::type::of(c).attr("__name__"))));
    }
  }
  return out;
}

void bind_studies(py::module_& m) {
  py::class_<PyPhantom>(m, "Phantom",
                        "A virtual patient: a case annotated from a truth model that is not the fit's (docs/studies.md), with "
                        "the truth's metrics.")
      .def_property_readonly("id", [](const PyPhantom& p) { return p.p->id; }, "The case id (phantom-<seed> unless given).")
      .def_property_readonly("seed", [](const PyPhantom& p) { return p.p->spec.seed; }, "The seed that drew the patient.")
      .def_property_readonly("case", [](const PyPhantom& p) { return phantom_case(*p.p); }, "The annotated case (a Case).")
      .def_property_readonly("truth", [](const PyPhantom& p) { return metric_dict(p.p->truth.values); },
                             "Every metric of the truth model by docs/metrics.md name.")
      .def_property_readonly("truth_curves", [](const PyPhantom& p) { return curves_list(p.p->truth); }, "The truth's curves.")
      .def_property_readonly("description", [](const PyPhantom& p) { return to_python(p.p->description()); },
                             "What was drawn and designed, with the sources of the ranges (truth/phantom.json).")
      .def_property_readonly("bone_names", [](const PyPhantom& p) { return bone_names(p.p->moved.bones); }, "Bone names, in the order of bone_poses.")
      .def_property_readonly("bone_poses", [](const PyPhantom& p) { return bone_poses(p.p->moved.bones); },
                             "(n, 4, 4) bone frames of the truth in the phantom frame, translations in mm.")
      .def("row", [](const PyPhantom& p) { return phantom_row(*p.p); },
           "A dict of the drawn anatomy and every truth metric (a row of phantom_table).")
      .def("write", [](const PyPhantom& p, const fs::path& out) {
            OutputOptions o;
            o.command = "phantom";
            o.option = "out_dir";
            OutputDir dir(out, o);
            write_phantom(*p.p, dir);
            return dir.commit();
          }, py::arg("out_dir"),
           "Writes the folder of `torsomorph phantom` (case.json and truth/) atomically; returns the folder written. "
           "Cases written so can be given to ablation and sweep by their path, as can the Phantom itself.")
      .def("__repr__", [](const PyPhantom& p) { return "<torsomorph.Phantom " + p.p->id + ">"; });

  m.def("phantom", [](std::uint64_t seed, const std::string& id, const std::optional<std::string>& convex, const std::string& resolution,
                      bool all_levels, double noise_mm, const py::kwargs& named) {
          return make_phantoms(phantom_spec(seed, id, named, convex, resolution, all_levels, noise_mm), 1, 1).front();
        }, py::arg("seed") = 1, py::kw_only(), py::arg("id") = "", py::arg("convex") = py::none(), py::arg("resolution") = "fine",
        py::arg("all_levels") = false, py::arg("noise_mm") = 1.0,
        (std::string("Builds the phantom of `seed` (the patient of `torsomorph phantom --seed`), without holding the GIL. ") + kNamedDoc +
         " convex: side of the thoracic (or single) curve's convexity, \"left\" or \"right\"; resolution: the truth's tissue mesh; "
         "all_levels: every level annotated on both radiographs; noise_mm: RMS error of every annotated point [0, 10]. "
         "Values no spine of the design can reproduce raise InputError.").c_str());
  m.def("cohort", [](std::uint64_t seed, int count, int jobs, const std::string& id, const std::optional<std::string>& convex,
                     const std::string& resolution, bool all_levels, double noise_mm, const py::kwargs& named) {
          if (count < 1 || count > 10000) throw InputError("cohort", "count", "must be in [1, 10000]");
          return make_phantoms(phantom_spec(seed, id, named, convex, resolution, all_levels, noise_mm), count, jobs);
        }, py::arg("seed"), py::arg("count"), py::kw_only(), py::arg("jobs") = 0, py::arg("id") = "", py::arg("convex") = py::none(),
        py::arg("resolution") = "fine", py::arg("all_levels") = false, py::arg("noise_mm") = 1.0,
        "The phantoms of seeds seed..seed+count-1 (`torsomorph phantom --cohort`), `jobs` at a time (0: the machine's cores), "
        "without holding the GIL; the other arguments as for phantom().");
  m.def("phantom_table", [](const std::vector<PyPhantom>& phantoms) {
          py::list rows;
          for (const PyPhantom& p : phantoms) rows.append(phantom_row(*p.p));
          return table(rows);
        }, py::arg("phantoms"),
        "A row per phantom: id, seed, the drawn anatomy and every truth metric; a pandas DataFrame when pandas is installed, "
        "else a list of dicts.");

  m.def("ablation", &run_py_ablation, py::arg("cases"), py::kw_only(), py::arg("params") = nullptr, py::arg("template") = nullptr,
        py::arg("resolution") = "default", py::arg("with_contact") = false, py::arg("jobs") = 1,
        "Fits each case with soft tissue and without (and with rib contact when with_contact), the study of `torsomorph "
        "ablation`, `jobs` fits at a time without holding the GIL. cases: case files (a phantom's truth/ beside its case is "
        "the reference, else the case's measurements) or Phantom objects. One row per case and variant: case, variant "
        "(soft_tissue, no_tissue, soft_tissue_contact), converged, status, iterations, solve_s, crossing_pairs (bone pairs "
        "whose surfaces cross, at rest and articulations aside), the apical rib statistics, every metric, error_<metric> "
        "against the reference, reference (truth or measurements); a pandas DataFrame when pandas is installed, else a list of dicts. "
        "Ctrl-C stops the study after the fits under way (KeyboardInterrupt).");

  m.def("sweep", &run_py_sweep, py::arg("cases"), py::arg("grid"), py::kw_only(), py::arg("params") = nullptr, py::arg("template") = nullptr,
        py::arg("soft_tissue") = true, py::arg("resolution") = "default", py::arg("jobs") = 1, py::arg("max_fits") = kDefaultMaxSweepFits,
        "Fits every case at every point of the grid {params key: values} (the study of `torsomorph sweep`; keys are paths "
        "of the params file such as \"joints.stiffness_scale\" or \"weights.apex.rotation_Nm_per_rad[1]\"), `jobs` fits at "
        "a time without holding the GIL. cases: case files or Phantom objects. One row per case and point: the case id, the "
        "keys' values, converged, status, iterations, solve_s, rib_follow, every metric and error_<metric> against the case's "
        "truth or measurements; a pandas DataFrame when pandas is installed, else a list of dicts. A grid of more than "
        "max_fits fits (cases x points) is refused before any work, like the command's --max-fits. Ctrl-C stops the "
        "study after the fits under way (KeyboardInterrupt).");
}

}  // namespace torsomorph::python
