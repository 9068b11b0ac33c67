#include "experiments/cli/phantom_command.h"

#include <cstdio>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "core/errors.h"
#include "core/input_file.h"
#include "core/output_dir.h"
#include "core/parallel.h"
#include "experiments/output/model_output.h"
#include "core/progress.h"
#include "experiments/output/provenance.h"

namespace torsomorph {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;


std::string patient_folder(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "P%03d", i + 1);
  return b;
}

}  // namespace

// case.json, truth/metrics.json, truth/phantom.json and truth/model.pvd (bones.vtp,
// tissue.vtu, skin, cartilage) and view.py into `out`, under `prefix`: the study makes the
// phantom, the command writes it, as a fit's result folder is written beside the fit.
void write_phantom(const Phantom& p, const OutputDir& out, const std::string& prefix) {
  out.write(prefix + "case.json", p.case_json.dump(2) + "\n");
  json truth;
  truth["format"] = kTruthFormat;
  truth["id"] = p.id;
  truth["metrics"] = values_json(p.truth);
  truth["curves"] = curves_json(p.truth);
  out.write(prefix + kTruthFolder + "/metrics.json", truth.dump(2) + "\n");
  // What made the truth: the program, and digests of the truth model's template and of
  // the phantom's description (its drawn anatomy, materials, stiffness and design).
  nlohmann::json description = p.description();
  description["provenance"] = provenance_json(template_digest(p.model->template_data()), content_digest(description.dump()));
  out.write(prefix + kTruthFolder + "/phantom.json", description.dump(2) + "\n");
  const fs::path folder = out.file(prefix + kTruthFolder);
  const ModelFiles files = write_model_files(*p.model, TargetSprings{}, p.solution, {}, kPhantomFrame, [&](const std::string& f) { return folder / f; },
                                             deformed_tissue_surfaces(*p.model, p.solution, kPhantomFrame));
  write_pvd(folder / "model.pvd", files.pvd);
  out.write(prefix + kTruthFolder + "/view.py", view_script());
}


int run_phantom_command(const PhantomOptions& o) {
  if (!is_printable_text(o.spec.id)) {
    throw InputError("phantom", "--id", "must be printable text (no control characters such as a newline), got \"" + printable(o.spec.id) + "\"");
  }
  OutputOptions out_options;
  out_options.command = "phantom";
  OutputDir out(o.out, out_options);
  const int n = o.cohort > 0 ? o.cohort : 1;
  std::vector<std::unique_ptr<Phantom>> phantoms(static_cast<size_t>(n));
  std::vector<std::string> errors(static_cast<size_t>(n));
  std::mutex print;
  // A cohort shows one progress line; a single phantom its phases.
  Progress progress("phantom", "patients", o.cohort > 0 ? static_cast<size_t>(n) : 0, !o.quiet && o.cohort > 0);
  parallel_for_each(n, o.jobs, [&](int i) {
    {
      PhantomSpec spec = o.spec;
      spec.seed = o.spec.seed + static_cast<std::uint64_t>(i);
      if (o.cohort > 0) spec.id = (o.spec.id.empty() ? std::string() : o.spec.id + "-") + patient_folder(i);
      try {
        phantoms[static_cast<size_t>(i)] = std::make_unique<Phantom>(make_phantom(spec, [&](const std::string& m) {
          if (o.quiet || o.cohort > 0) return;
          std::lock_guard<std::mutex> lock(print);
          std::fprintf(stderr, "phantom %s: %s\n", spec.id.empty() ? ("seed " + std::to_string(spec.seed)).c_str() : spec.id.c_str(), m.c_str());
        }));
      } catch (const std::invalid_argument& e) {
        errors[static_cast<size_t>(i)] = e.what();
      }
      progress.step(!errors[static_cast<size_t>(i)].empty());
    }
  });
  if (o.cohort > 0) progress.finish();
  for (int i = 0; i < n; ++i) {
    if (!errors[static_cast<size_t>(i)].empty()) {
      throw InputError("phantom", "", "seed " + std::to_string(o.spec.seed + static_cast<std::uint64_t>(i)) + ": " + errors[static_cast<size_t>(i)]);
    }
  }

  if (o.cohort == 0) {
    write_phantom(*phantoms[0], out);
  } else {
    std::ostringstream csv;
    csv.precision(6);
    const char* keys[] = {"MT_Cobb_deg", "TLL_Cobb_deg", "AVT_thorax_mm", "AVT_lumbar_mm", "TK_deg", "LL_deg", "PLR_deg", "RVAD_8_deg", "RH_8_mm"};
    csv << "patient,seed,id,age_years,stature_mm,rib_cage_width_mm";
    for (const char* k : keys) csv << ',' << k;
    csv << '\n';
    for (int i = 0; i < n; ++i) {
      const Phantom& p = *phantoms[static_cast<size_t>(i)];
      write_phantom(p, out, patient_folder(i) + "/");
      csv << patient_folder(i) << ',' << p.spec.seed << ',' << p.id << ',' << p.anatomy.age_years << ',' << p.anatomy.stature_mm << ','
          << p.anatomy.rib_cage_width_mm;
      for (const char* k : keys) {
        csv << ',';
        if (const auto v = p.truth.value(k)) csv << *v;
      }
      csv << '\n';
    }
    // Phantoms are made by their own models (each patient's phantom.json gives its digests):
    // no one template or parameter set made the cohort.
    out.write("cohort.csv", provenance_csv_comment(provenance_json("none", "none")) + csv.str());
  }
  const std::filesystem::path dest = out.commit();
  if (!o.quiet) std::printf("phantom: %d patient%s in %s\n", n, n == 1 ? "" : "s", display_path(dest).c_str());
  return 0;
}

}  // namespace torsomorph
