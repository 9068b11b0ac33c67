#pragma once
/// @file
/// Virtual patients with a known ground truth (`torsomorph phantom`).
///
/// A phantom is made by a model that is not the fitting model: its anatomy is drawn within
/// published ranges (age, stature, rib-cage width, kyphosis, lordosis, vertebra size), its
/// tissue is meshed finer, its joint stiffness (per segment and axis) and its tissue and
/// cartilage moduli are drawn around other values than the fit's defaults, and its posture is
/// not produced by target springs: the vertebrae and the pelvis are prescribed (Dirichlet
/// conditions on their poses) along a designed scoliotic spine, and the ribs, sternum and
/// soft tissue settle to the static equilibrium of that model. The design is adjusted until
/// the named spine values (`mt_cobb_deg`, ...) measure within 0.1 deg / 0.1 mm on the truth.
/// The truth is then annotated like a pair of radiographs, with noise on every point.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anatomy/template_generator.h"
#include "core/output_dir.h"
#include "coupling/newton_solver.h"
#include "experiments/fit/torso_model.h"
#include "experiments/metrics/metrics.h"

namespace torsomorph {

struct PhantomSpec {
  std::uint64_t seed = 1;
  std::string id;  ///< default "phantom-<seed>"
  /// Spine values the truth must measure (docs/metrics.md names MT_Cobb_deg, TLL_Cobb_deg, TK_deg,
  /// LL_deg, AVT_thorax_mm, AVT_lumbar_mm, PLR_deg); unset ones are drawn from the seed.
  std::optional<double> mt_cobb_deg, tll_cobb_deg, kyphosis_deg, lordosis_deg, avt_thorax_mm, avt_lumbar_mm, plr_deg;
  std::optional<std::string> convex;  ///< side of the thoracic (or single) curve's convexity: "right" | "left"
  /// Apical axial rotation as a fraction of each curve's Cobb angle (drawn in [0.35, 0.65]
  /// when unset; the fit assumes 0.52).
  std::optional<double> apical_rotation_ratio;
  std::string resolution = "fine";    ///< tissue mesh of the truth model (the fit's default is "default")
  bool all_levels = false;            ///< every level annotated on both images
  double noise_mm = 1.0;              ///< RMS distance error of every annotated point [mm]
};

/// A named spine value of a spec: its key (the Python keyword and PhantomSpec field), the
/// command's flag, what it is, its range and unit. make_phantom refuses a value outside it.
struct PhantomNamedValue {
  const char* key;   ///< "mt_cobb_deg", ...
  const char* flag;  ///< "--mt-cobb", ...
  const char* what;
  double lo, hi;
  const char* unit;  ///< "deg", "mm" or ""
  std::optional<double> PhantomSpec::*field;
};
const std::vector<PhantomNamedValue>& phantom_named_values();

/// One designed curve of the truth's spine.
struct PhantomCurve {
  std::string region;        ///< main_thoracic | thoracolumbar_lumbar
  std::string upper, lower;  ///< end vertebrae
  int convex = 0;            ///< +1 convex to the patient's left, -1 to the right
  double cobb_deg = 0.0;     ///< as designed (the truth's measured value is in `truth`)
  double apical_rotation_deg = 0.0;
};

struct Phantom {
  std::string id;
  PhantomSpec spec;
  TemplateParameters anatomy;
  double tissue_youngs_modulus = 0.0, tissue_poisson_ratio = 0.0;        ///< [Pa]
  double cartilage_youngs_modulus = 0.0, cartilage_poisson_ratio = 0.0;  ///< [Pa]
  double cavity_youngs_modulus = 0.0, cavity_poisson_ratio = 0.0;        ///< [Pa]
  std::map<std::string, Vector6d> joint_scales;  ///< per segment: factors on the template's stiffness
  std::vector<PhantomCurve> curves;
  std::vector<std::string> no_sagittal, not_annotated;
  int load_steps = 0;               ///< increments of the prescribed poses
  std::vector<NewtonReport> solves; ///< one per load step
  std::unique_ptr<TorsoModel> model;  ///< the truth model (its template is the rest state)
  Configuration solution;
  TorsoTemplate moved;  ///< bones and landmarks of the truth [mm]
  Metrics truth;        ///< every metric of docs/metrics.md on the truth
  std::vector<RibFollow> rib_follow;  ///< the ribs of the main thoracic apex and its neighbours
  nlohmann::json case_json;

  /// What was drawn and designed, with the sources of the ranges (truth/phantom.json).
  nlohmann::json description() const;
};

/// The normal-dose patient of Koutras et al. 2022 (their Table 4, "patient 1") as a phantom
/// spec: its published spine values (MT 33, TL/L 24 deg, AVT 24 / 7 mm, TK 30, LL 44,
/// PLR 0 deg, thoracic curve convex right), a coarse truth mesh; seed and the rest as given.
PhantomSpec table4_patient_spec(std::uint64_t seed);
/// The values Koutras et al. 2022 measured on that patient's radiographs (their Table 4) for
/// the rib cage and the sternum, by docs/metrics.md names; RVAD_6_deg is RVA_L6 - RVA_R6 of the
/// published pair.
std::map<std::string, double> table4_patient_rib_measurements();

/// Builds a phantom; throws std::invalid_argument for named values it cannot reproduce
/// (out of the ranges a scoliotic adolescent spine of this design allows) and
/// std::runtime_error when the truth model does not reach its equilibrium.
Phantom make_phantom(const PhantomSpec& spec, const ProgressCallback& progress = {});

/// The frame a phantom's truth files are in (their `frame` field data).
inline constexpr const char* kPhantomFrame =
    "phantom frame: the virtual patient's own model space (the template's axes and origin: x patient's left, y superior, "
    "z anterior, mm); its case file's radiographs are this frame scaled and shifted, so a fit of the case lies in the case "
    "frame, offset from this one";

/// Name of the truth folder beside a phantom's case file, read by the ablation.
inline constexpr const char* kTruthFolder = "truth";
/// The `format` of truth/metrics.json.
inline constexpr const char* kTruthFormat = "torsomorph-truth/1";

}  // namespace torsomorph
