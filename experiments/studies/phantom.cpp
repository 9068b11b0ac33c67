#include "experiments/studies/phantom.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "core/units.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "core/so3.h"
#include "experiments/case/case_file.h"
#include "experiments/fit/fit.h"
#include "experiments/metrics/curves.h"
#include "experiments/studies/synthetic_case.h"

namespace torsomorph {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kLevels = 17;

class Random {
 public:
  explicit Random(std::uint64_t seed) : g_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g_); }
  double normal(double mean, double sd, double lo, double hi) {
    return std::clamp(std::normal_distribution<double>(mean, sd)(g_), lo, hi);
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g_); }

 private:
  std::mt19937_64 g_;
};

// Median stature of girls by age [mm]: CDC 2000 growth charts, 50th percentile (11 y
// 144 cm, 12 y 151, 13 y 157, 14 y 160, 15 y 162, 16 y 162.5, 17 y 163).
double median_stature_girls(double age) {
  static const double table[] = {1440.0, 1510.0, 1570.0, 1600.0, 1620.0, 1625.0, 1630.0};
  const double a = std::clamp(age, 11.0, 17.0) - 11.0;
  const int i = std::min(static_cast<int>(a), 5);
  return table[i] + (a - i) * (table[i + 1] - table[i]);
}

double smoothstep(double t) { return 0.5 * (1.0 - std::cos(kPi * std::clamp(t, 0.0, 1.0))); }

// The design of the truth's spine: its curves and the values the named metrics adjust.
struct Knobs {
  enum { kFirstCobb, kSecondCobb, kOffset, kBase, kKyphosis, kLordosis, kCount };
};

struct SpineDesign {
  std::vector<PhantomCurve> curves;      // cobb_deg: the amplitudes (knobs 0 and 1)
  Eigen::Matrix<double, Knobs::kCount, 1> k = Eigen::Matrix<double, Knobs::kCount, 1>::Zero();
  double top_fraction = 0.5;  // frontal tilt of T1 as a fraction of the first end vertebra's
  double rotation_ratio = 0.52;
  double plr_deg = 0.0;
};

// Frontal tilt of each level's upper endplate [deg]: cosine blends between the end
// vertebrae of the curves (zero slope there, so they are the most tilted ones).
std::vector<double> frontal_tilts(const SpineDesign& d) {
  std::vector<std::pair<int, double>> knots;
  double tilt = d.k[Knobs::kOffset];
  for (size_t c = 0; c < d.curves.size(); ++c) {
    const PhantomCurve& cv = d.curves[c];
    if (knots.empty() || knots.back().first != level_index(cv.upper)) knots.push_back({level_index(cv.upper), tilt});
    tilt += cv.convex * d.k[c == 0 ? Knobs::kFirstCobb : Knobs::kSecondCobb];
    knots.push_back({level_index(cv.lower), tilt});
  }
  std::vector<double> phi(kLevels);
  const int first = knots.front().first, last = knots.back().first;
  for (int i = 0; i < kLevels; ++i) {
    double v;
    if (i <= first) {
      const double top = d.top_fraction * knots.front().second;
      v = first == 0 ? knots.front().second : top + (knots.front().second - top) * smoothstep(double(i) / first);
    } else if (i >= last) {
      v = last == kLevels - 1 ? knots.back().second
                              : knots.back().second + (d.k[Knobs::kBase] - knots.back().second) * smoothstep(double(i - last) / (kLevels - 1 - last));
    } else {
      size_t s = 0;
      while (knots[s + 1].first < i) ++s;
      const auto [a, ta] = knots[s];
      const auto [b, tb] = knots[s + 1];
      v = ta + (tb - ta) * smoothstep(double(i - a) / (b - a));
    }
    phi[static_cast<size_t>(i)] = v;
  }
  return phi;
}

// The incremental pose of every vertebra (about the world origin, mm) and of the pelvis.
struct SpinePose {
  std::vector<Pose> vertebra;  // 17 increments X' = D X
  Pose pelvis;
};

Pose interpolated(const Pose& d, const Eigen::Vector3d& centre, double s) {
  // Rotation about `centre` by the fraction s of d's rotation, centre moved by s of its move.
  Pose out;
  out.R = exp_so3(s * log_so3(d.R));
  const Eigen::Vector3d moved = centre + s * (d.apply(centre) - centre);
  out.t = moved - out.R * centre;
  return out;
}

SpinePose spine_pose(const TorsoTemplate& rest, const SpineDesign& d) {
  const auto& names = template_vertebra_names();
  const std::vector<double> phi = frontal_tilts(d);
  std::vector<Eigen::Matrix3d> dR(kLevels);
  std::vector<Eigen::Vector3d> c(kLevels);
  for (int i = 0; i < kLevels; ++i) {
    const std::string& v = names[static_cast<size_t>(i)];
    const Landmark* up = rest.landmark(v + ".upper_endplate");
    c[static_cast<size_t>(i)] = rest.landmark(v + ".center")->position;
    const double dphi = phi[static_cast<size_t>(i)] - frontal_tilt_deg(up->normal);
    const double dpsi = i <= 11 ? d.k[Knobs::kKyphosis] * (0.5 - i / 11.0)
                                : -0.5 * d.k[Knobs::kKyphosis] + d.k[Knobs::kLordosis] * (i - 11) / 5.0;
    double beta = 0.0;
    for (size_t k = 0; k < d.curves.size(); ++k) {
      const PhantomCurve& cv = d.curves[k];
      const int u = level_index(cv.upper), l = level_index(cv.lower);
      if (i <= u || i >= l) continue;
      const double sn = std::sin(kPi * (i - u) / double(l - u));
      beta += d.rotation_ratio * d.k[k == 0 ? Knobs::kFirstCobb : Knobs::kSecondCobb] * cv.convex * sn * sn;
    }
    const Eigen::Vector3d axis = up->normal.normalized() * (up->normal.y() < 0.0 ? -1.0 : 1.0);
    dR[static_cast<size_t>(i)] = exp_so3(Eigen::Vector3d(0.0, 0.0, -dphi * kDegree)) * exp_so3(Eigen::Vector3d(dpsi * kDegree, 0.0, 0.0)) *
                                 exp_so3(beta * kDegree * axis);
  }
  // Centres chained from L5 (in place on the pelvis) upwards, each segment turned by the
  // mean rotation of its two vertebrae.
  std::vector<Eigen::Vector3d> moved(kLevels);
  moved[kLevels - 1] = c[kLevels - 1];
  for (int i = kLevels - 2; i >= 0; --i) {
    const Eigen::Matrix3d& a = dR[static_cast<size_t>(i + 1)];
    const Eigen::Matrix3d Q = a * exp_so3(0.5 * log_so3(a.transpose() * dR[static_cast<size_t>(i)]));
    moved[static_cast<size_t>(i)] = moved[static_cast<size_t>(i + 1)] + Q * (c[static_cast<size_t>(i)] - c[static_cast<size_t>(i + 1)]);
  }
  SpinePose p;
  for (int i = 0; i < kLevels; ++i) {
    p.vertebra.push_back(Pose{dR[static_cast<size_t>(i)], moved[static_cast<size_t>(i)] - dR[static_cast<size_t>(i)] * c[static_cast<size_t>(i)]});
  }
  const Eigen::Vector3d s1 = rest.landmark("pelvis.S1")->position;
  p.pelvis.R = exp_so3(Eigen::Vector3d(0.0, 0.0, d.plr_deg * kDegree));
  p.pelvis.t = s1 - p.pelvis.R * s1;
  return p;
}

// Landmarks of the spine and pelvis moved by the design (the ribs stay where they are).
std::vector<Landmark> spine_landmarks(const TorsoTemplate& rest, const SpinePose& p) {
  std::vector<Landmark> out;
  for (Landmark l : rest.landmarks) {
    const int li = level_index(l.bone);
    const Pose* move = li >= 0 ? &p.vertebra[static_cast<size_t>(li)] : (l.bone == "pelvis" ? &p.pelvis : nullptr);
    if (!move) continue;
    l.position = move->apply(l.position);
    l.normal = move->R * l.normal;
    out.push_back(l);
  }
  return out;
}

struct NamedValue {
  std::string metric;
  double value;
  int knob;
};

double metric_or_nan(const Metrics& m, const std::string& name) {
  return m.value(name).value_or(std::numeric_limits<double>::quiet_NaN());
}

// Adjusts the knobs of the named values until the design measures them (Newton on the
// square system, forward-difference Jacobian, backtracking on the residual's norm).
void reproduce(const TorsoTemplate& rest, SpineDesign& d, const std::vector<NamedValue>& named) {
  if (named.empty()) return;
  const int n = static_cast<int>(named.size());
  auto residual = [&](const SpineDesign& x) {
    const Metrics m = compute_metrics(spine_landmarks(rest, spine_pose(rest, x)));
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) r(i) = metric_or_nan(m, named[static_cast<size_t>(i)].metric) - named[static_cast<size_t>(i)].value;
    return r;
  };
  Eigen::VectorXd r = residual(d);
  for (int it = 0; it < 40 && !(r.allFinite() && r.cwiseAbs().maxCoeff() < 0.01); ++it) {
    if (!r.allFinite()) break;
    Eigen::MatrixXd J(n, n);
    for (int j = 0; j < n; ++j) {
      SpineDesign e = d;
      e.k[named[static_cast<size_t>(j)].knob] += 0.05;
      J.col(j) = (residual(e) - r) / 0.05;
    }
    if (!J.allFinite()) break;
    const Eigen::VectorXd step = -J.colPivHouseholderQr().solve(r);
    double s = 1.0;
    bool better = false;
    for (int t = 0; t < 12 && !better; ++t, s *= 0.5) {
      SpineDesign e = d;
      for (int j = 0; j < n; ++j) e.k[named[static_cast<size_t>(j)].knob] += s * std::clamp(step(j), -15.0, 15.0);
      const Eigen::VectorXd re = residual(e);
      if (re.allFinite() && re.norm() < r.norm()) {
        d = e;
        r = re;
        better = true;
      }
    }
    if (!better) break;
  }
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(r(i)) && std::abs(r(i)) < 0.1)) {
      std::ostringstream msg;
      msg << "cannot build a spine measuring " << named[static_cast<size_t>(i)].metric << " = " << named[static_cast<size_t>(i)].value
          << " with the other named values (reached "
          << (std::isfinite(r(i)) ? std::to_string(r(i) + named[static_cast<size_t>(i)].value) : std::string("no such curve")) << ")";
      throw std::invalid_argument(msg.str());
    }
  }
}

const char* kSources =
    "age 11-17 y uniform; stature: CDC 2000 girls' median by age, SD 65 mm; rib-cage width: the template's 250 mm at 1600 mm "
    "scaled by stature, SD 6 % (assumed; Wan et al.'s width/depth ratio 1.64 +- 0.14 shows a spread of that order); kyphosis "
    "T1-T12 of the rest spine N(35, 10) deg in [15, 60] (AIS hypokyphosis: T4-T12 27.1 +- 18.8 vs 37.7 +- 15.1 deg in controls, "
    "Scoliosis Spinal Disord 2018); lordosis L1-L5 N(45, 10) in [25, 65] (L1-S1 54.9 +- 14.8 in AIS); vertebra size factor "
    "N(1, 0.05) (Panjabi et al. 1991 SDs of endplate dimensions about 5-8 %); joint stiffness factors per segment and axis "
    "log-normal, SD 0.35 in log, in [0.5, 2] (specimen-to-specimen spread of spinal stiffness is of that order); soft tissue "
    "E log-uniform 5-20 kPa, nu 0.45-0.49 (resting muscle and fat: shear moduli of 2 to 6 kPa by MR elastography); costal cartilage E 11-33 MPa "
    "(Weber et al. 2021), nu 0.40; apical axial rotation 35-65 % of the Cobb angle";

}  // namespace

json Phantom::description() const {
  json j;
  j["format"] = "torsomorph-phantom/1";
  j["id"] = id;
  j["seed"] = spec.seed;
  j["anatomy"] = {{"age_years", anatomy.age_years},
                  {"stature_mm", anatomy.stature_mm},
                  {"rib_cage_width_mm", anatomy.rib_cage_width_mm},
                  {"kyphosis_deg", anatomy.kyphosis_deg},
                  {"lordosis_deg", anatomy.lordosis_deg},
                  {"vertebra_scale", anatomy.vertebra_scale},
                  {"resolution", anatomy.resolution}};
  j["materials"] = {{"soft_tissue", {{"youngs_modulus_Pa", tissue_youngs_modulus}, {"poisson_ratio", tissue_poisson_ratio}}},
                    {"costal_cartilage", {{"youngs_modulus_Pa", cartilage_youngs_modulus}, {"poisson_ratio", cartilage_poisson_ratio}}},
                    {"thoracic_cavity", {{"youngs_modulus_Pa", cavity_youngs_modulus}, {"poisson_ratio", cavity_poisson_ratio}}}};
  json scales = json::object();
  for (const auto& [seg, f] : joint_scales) {
    scales[seg] = {{"translation", {f(0), f(1), f(2)}}, {"rotation", {f(3), f(4), f(5)}}};
  }
  j["joint_segment_scales"] = scales;
  json cv = json::array();
  for (const PhantomCurve& c : curves) {
    cv.push_back({{"region", c.region}, {"upper_end", c.upper}, {"lower_end", c.lower},
                  {"convex", c.convex > 0 ? "left" : "right"}, {"design_cobb_deg", c.cobb_deg},
                  {"apical_rotation_deg", c.apical_rotation_deg}});
  }
  j["curves"] = cv;
  j["annotation"] = {{"noise_mm", spec.noise_mm}, {"no_sagittal", no_sagittal}, {"not_annotated", not_annotated}};
  json steps = json::array();
  for (const NewtonReport& r : solves) steps.push_back({{"status", r.status}, {"iterations", r.iterations}, {"time_s", r.time_total}});
  j["equilibrium"] = {{"load_steps", load_steps}, {"solves", steps},
                      {"prescribed", "T1..L5 and pelvis poses (Dirichlet); ribs, sternum and tissue free"}};
  j["rib_follow"] = rib_follow_json(rib_follow);
  j["sources"] = kSources;
  return j;
}

PhantomSpec table4_patient_spec(std::uint64_t seed) {
  PhantomSpec s;
  s.seed = seed;
  s.mt_cobb_deg = 33.0;
  s.tll_cobb_deg = 24.0;
  s.avt_thorax_mm = 24.0;
  s.avt_lumbar_mm = 7.0;
  s.kyphosis_deg = 30.0;
  s.lordosis_deg = 44.0;
  s.plr_deg = 0.0;
  s.convex = "right";
  s.resolution = "coarse";
  return s;
}

std::map<std::string, double> table4_patient_rib_measurements() {
  return {{"RVA_R6_deg", 46.0}, {"RVA_L6_deg", 101.0}, {"RVAD_6_deg", 55.0}, {"RH_8_mm", 33.0},
          {"RSD_7_12_mm", 20.0}, {"AVBR", 0.64},       {"STNT_y_mm", 165.0}};
}

namespace {
Phantom make_phantom_here(const PhantomSpec& spec, const ProgressCallback& progress);
}  // namespace

const std::vector<PhantomNamedValue>& phantom_named_values() {
  static const std::vector<PhantomNamedValue> v = {
      {"mt_cobb_deg", "--mt-cobb", "main thoracic Cobb angle of the truth (MT_Cobb_deg)", 5.0, 90.0, "deg", &PhantomSpec::mt_cobb_deg},
      {"tll_cobb_deg", "--tll-cobb", "thoracolumbar/lumbar Cobb angle (TLL_Cobb_deg)", 5.0, 90.0, "deg", &PhantomSpec::tll_cobb_deg},
      {"kyphosis_deg", "--kyphosis", "T1-T12 kyphosis (TK_deg)", 0.0, 80.0, "deg", &PhantomSpec::kyphosis_deg},
      {"lordosis_deg", "--lordosis", "L1-L5 lordosis (LL_deg)", 0.0, 90.0, "deg", &PhantomSpec::lordosis_deg},
      {"avt_thorax_mm", "--avt-thorax", "thoracic apical translation (AVT_thorax_mm)", 0.0, 120.0, "mm", &PhantomSpec::avt_thorax_mm},
      {"avt_lumbar_mm", "--avt-lumbar", "lumbar apical translation (AVT_lumbar_mm)", 0.0, 120.0, "mm", &PhantomSpec::avt_lumbar_mm},
      {"plr_deg", "--plr", "pelvic lateral rotation (PLR_deg)", 0.0, 15.0, "deg", &PhantomSpec::plr_deg},
      {"apical_rotation_ratio", "--apical-rotation-ratio", "apical axial rotation per degree of Cobb", 0.0, 1.0, "", &PhantomSpec::apical_rotation_ratio},
  };
  return v;
}

Phantom make_phantom(const PhantomSpec& spec, const ProgressCallback& progress) {
  // One BLAS thread: the truth is the same to the last bit made alone, in a cohort, or on
  // a machine with another number of cores.
  Phantom p;
  with_one_blas_thread([&] { p = make_phantom_here(spec, progress); });
  return p;
}

namespace {

// Factors on a segment's joint stiffness per axis, log-normal within [0.5, 2].
Vector6d joint_factors(Random& rnd) {
  Vector6d f;
  for (int i = 0; i < 6; ++i) f(i) = std::exp(rnd.normal(0.0, 0.35, std::log(0.5), std::log(2.0)));
  return f;
}

// The patient's anatomy, tissue materials and joint stiffness factors, drawn.
void draw_anatomy(const PhantomSpec& spec, Random& rnd, Phantom& p) {
  TemplateParameters& a = p.anatomy;
  a.age_years = std::round(rnd.uniform(11.0, 17.0) * 10.0) / 10.0;
  const double median = median_stature_girls(a.age_years);
  a.stature_mm = rnd.normal(median, 65.0, median - 130.0, median + 130.0);
  a.rib_cage_width_mm = 250.0 * a.stature_mm / 1600.0 * rnd.normal(1.0, 0.06, 0.88, 1.12);
  a.kyphosis_deg = rnd.normal(35.0, 10.0, 15.0, 60.0);
  a.lordosis_deg = rnd.normal(45.0, 10.0, 25.0, 65.0);
  a.vertebra_scale = rnd.normal(1.0, 0.05, 0.9, 1.1);
  a.resolution = spec.resolution;
  p.tissue_youngs_modulus = std::exp(rnd.uniform(std::log(5e3), std::log(20e3)));
  p.tissue_poisson_ratio = rnd.uniform(0.45, 0.49);
  p.cartilage_youngs_modulus = rnd.uniform(11e6, 33e6);
  p.cartilage_poisson_ratio = 0.40;
  for (const std::string& seg : joint_segments()) {
    if (seg != "costotransverse") p.joint_scales[seg] = joint_factors(rnd);
  }

}

// The spine's curves as drawn or named: which curves (mt, tll), their ends and Cobb angles,
// the balance of the spine, the apical rotation and the pelvis.
SpineDesign draw_spine_design(const PhantomSpec& spec, Random& rnd, bool& mt, bool& tll) {
  const std::vector<std::string>& names = template_vertebra_names();
  SpineDesign d;
  const int thoracic_convex = spec.convex ? (*spec.convex == "left" ? 1 : -1) : (rnd.chance(0.85) ? -1 : 1);
  mt = true;
  tll = true;
  if (spec.mt_cobb_deg || spec.tll_cobb_deg) {
    mt = spec.mt_cobb_deg.has_value();
    tll = spec.tll_cobb_deg.has_value();
  } else {
    const double u = rnd.uniform(0.0, 1.0);
    mt = u < 0.8;
    tll = u >= 0.3;
  }
  const int mt_upper = rnd.integer(3, 5), mt_lower = rnd.integer(10, 12);  // T4..T6, T11..L1
  const int tll_lower = rnd.integer(14, 15);                               // L3..L4
  const double mt_cobb = spec.mt_cobb_deg.value_or(rnd.uniform(15.0, 55.0));
  const double tll_cobb = spec.tll_cobb_deg.value_or(mt ? rnd.uniform(10.0, 0.9 * mt_cobb) : rnd.uniform(15.0, 45.0));
  if (mt) d.curves.push_back({"main_thoracic", names[static_cast<size_t>(mt_upper)], names[static_cast<size_t>(mt_lower)], thoracic_convex, mt_cobb, 0.0});
  if (tll) {
    const int upper = mt ? mt_lower : rnd.integer(9, 11);
    d.curves.push_back({"thoracolumbar_lumbar", names[static_cast<size_t>(upper)], names[static_cast<size_t>(tll_lower)],
                        mt ? -thoracic_convex : thoracic_convex, tll_cobb, 0.0});
  }
  d.k[Knobs::kFirstCobb] = d.curves[0].cobb_deg;
  d.k[Knobs::kSecondCobb] = d.curves.size() > 1 ? d.curves[1].cobb_deg : 0.0;
  // The first end vertebra tilted by about half the first curve (a balanced spine), T1 and
  // L5 back towards level.
  d.k[Knobs::kOffset] = -d.curves[0].convex * d.curves[0].cobb_deg * rnd.uniform(0.4, 0.6);
  d.top_fraction = rnd.uniform(0.4, 0.8);
  {
    double last = d.k[Knobs::kOffset];
    for (size_t c = 0; c < d.curves.size(); ++c) last += d.curves[c].convex * d.k[c == 0 ? Knobs::kFirstCobb : Knobs::kSecondCobb];
    d.k[Knobs::kBase] = last * rnd.uniform(0.2, 0.6);
  }
  d.rotation_ratio = spec.apical_rotation_ratio.value_or(rnd.uniform(0.35, 0.65));
  d.plr_deg = spec.plr_deg ? *spec.plr_deg * (rnd.chance(0.5) ? 1.0 : -1.0) : rnd.normal(0.0, 1.5, -4.0, 4.0);
  return d;
}

// The truth's rest state: the drawn anatomy with the drawn materials.
TorsoTemplate truth_rest_template(const Phantom& p) {
  TorsoTemplate rest = generate_template(p.anatomy, true);
  set_material(rest.tissue, MaterialRole::kSoftTissue, p.tissue_youngs_modulus, p.tissue_poisson_ratio);
  set_material(rest.tissue, MaterialRole::kCostalCartilage, p.cartilage_youngs_modulus, p.cartilage_poisson_ratio);
  set_material(rest.tissue, MaterialRole::kThoracicCavity, p.cavity_youngs_modulus, p.cavity_poisson_ratio);
  return rest;
}

// The values the spec names, each with the design knob that reaches it.
std::vector<NamedValue> named_values(const PhantomSpec& spec, const SpineDesign& d, bool mt, bool tll) {
  std::vector<NamedValue> named;
  auto first_of = [&](const std::string& region) {
    for (size_t c = 0; c < d.curves.size(); ++c) {
      if (d.curves[c].region == region) return static_cast<int>(c == 0 ? Knobs::kFirstCobb : Knobs::kSecondCobb);
    }
    return -1;
  };
  if (spec.mt_cobb_deg) named.push_back({"MT_Cobb_deg", *spec.mt_cobb_deg, first_of("main_thoracic")});
  if (spec.tll_cobb_deg) named.push_back({"TLL_Cobb_deg", *spec.tll_cobb_deg, first_of("thoracolumbar_lumbar")});
  if (spec.avt_thorax_mm) {
    if (!mt) throw std::invalid_argument("AVT_thorax_mm needs a main thoracic curve (give --mt-cobb)");
    named.push_back({"AVT_thorax_mm", *spec.avt_thorax_mm, Knobs::kOffset});
  }
  if (spec.avt_lumbar_mm) {
    if (!tll) throw std::invalid_argument("AVT_lumbar_mm needs a thoracolumbar/lumbar curve (give --tll-cobb)");
    named.push_back({"AVT_lumbar_mm", *spec.avt_lumbar_mm, Knobs::kBase});
  }
  if (spec.kyphosis_deg) named.push_back({"TK_deg", *spec.kyphosis_deg, Knobs::kKyphosis});
  if (spec.lordosis_deg) named.push_back({"LL_deg", *spec.lordosis_deg, Knobs::kLordosis});
  return named;
}

// The truth's equilibrium under the prescribed spine and pelvis, in load steps.
void solve_truth(Phantom& p, const TorsoTemplate& rest, const SpinePose& pose, const std::function<void(const std::string&)>& say) {
  const std::vector<std::string>& names = template_vertebra_names();
  p.model = std::make_unique<TorsoModel>(rest, TorsoModelOptions{.soft_tissue = true, .joint_stiffness_scale = 1.0, .segment_scales = p.joint_scales});
  TorsoModel& model = *p.model;
  std::vector<std::pair<int, const Pose*>> prescribed;
  for (int i = 0; i < kLevels; ++i) prescribed.push_back({model.bone(names[static_cast<size_t>(i)]), &pose.vertebra[static_cast<size_t>(i)]});
  prescribed.push_back({model.bone("pelvis"), &pose.pelvis});
  NewtonOptions solver;
  double largest_turn = 0.0, largest_move = 0.0;
  for (const auto& [b, X] : prescribed) {
    const Eigen::Vector3d centre = rest.bones[static_cast<size_t>(b)].frame.t;
    largest_turn = std::max(largest_turn, log_so3(X->R).norm() / kDegree);
    largest_move = std::max(largest_move, (X->apply(centre) - centre).norm());
    for (int k = 0; k < 6; ++k) solver.fixed_dofs.push_back(model.rest().layout().body(b) + k);
  }
  // Load steps of at most 15 deg and 30 mm (Newton takes those in 8-10 iterations from the
  // previous equilibrium); a step that fails restarts the solve with twice as many.
  int steps = std::max({1, static_cast<int>(std::ceil(largest_turn / 15.0)), static_cast<int>(std::ceil(largest_move / 30.0))});
  for (;; steps *= 2) {
    p.load_steps = steps;
    p.solves.clear();
    p.solution = model.rest();
    bool ok = true;
    for (int step = 1; step <= steps && ok; ++step) {
      const double s = double(step) / steps;
      for (const auto& [b, X] : prescribed) {
        const Pose& rest_mm = rest.bones[static_cast<size_t>(b)].frame;
        Pose now = interpolated(*X, rest_mm.t, s) * rest_mm;
        now.t *= kMillimetre;
        p.solution.body(b) = now;
      }
      say("truth equilibrium, step " + std::to_string(step) + " of " + std::to_string(steps));
      p.solves.push_back(newton_solve(model.energies(), p.solution, solver));
      ok = p.solves.back().converged;
    }
    if (ok) break;
    if (steps >= 64) {
      throw std::runtime_error("the truth model of " + p.id + " did not reach equilibrium in " + std::to_string(steps) + " load steps (" +
                               p.solves.back().status + ")");
    }
  }
}

// The truth's metrics, which must reproduce every named value.
void measure_truth(Phantom& p, const TorsoTemplate& rest, const std::vector<NamedValue>& named) {
  p.moved = moved_template(rest, p.solution);
  std::map<std::string, const TriangleMesh*> surfaces;
  for (const TemplateBone& b : p.moved.bones) surfaces[b.name] = &b.surface;
  p.truth = measure(p.moved.landmarks, surfaces);
  p.rib_follow = apical_rib_follow(rest, p.moved, p.truth);
  for (const NamedValue& nv : named) {
    const std::optional<double> v = p.truth.value(nv.metric);
    if (!v || std::abs(*v - nv.value) > 0.5) throw std::runtime_error("the truth of " + p.id + " does not reproduce " + nv.metric);
  }

}

// The radiographs' annotation of the truth: scales, levels left out, the case file.
void annotate_truth(const PhantomSpec& spec, Random& rnd, Phantom& p) {
  const std::vector<std::string>& names = template_vertebra_names();
  SyntheticCaseSpec ann;
  ann.id = p.id;
  ann.seed = spec.seed ^ 0xA5A5A5A5ull;
  ann.noise_mm = spec.noise_mm / std::sqrt(2.0);  // per coordinate
  ann.frontal_mm_per_px = std::round(rnd.uniform(0.25, 0.35) * 1000.0) / 1000.0;
  ann.sagittal_mm_per_px = std::round(rnd.uniform(0.25, 0.35) * 1000.0) / 1000.0;
  if (!spec.all_levels) {
    if (rnd.chance(0.5)) {
      const int k = rnd.integer(2, 5);
      for (int i = 0; i < k; ++i) p.no_sagittal.push_back(names[static_cast<size_t>(i)]);
    }
    if (rnd.chance(0.25)) p.not_annotated.push_back(names[static_cast<size_t>(rnd.integer(6, 14))]);
  }
  ann.no_sagittal = p.no_sagittal;
  ann.not_annotated = p.not_annotated;
  ChestWall chest;
  {
    const TriangleMesh& l6 = p.moved.bones[static_cast<size_t>(p.moved.bone_index("rib_L6"))].surface;
    const TriangleMesh& r6 = p.moved.bones[static_cast<size_t>(p.moved.bone_index("rib_R6"))].surface;
    int il = 0, ir = 0;
    l6.vertices.row(0).maxCoeff(&il);
    r6.vertices.row(0).minCoeff(&ir);
    chest = {l6.vertices.col(il), r6.vertices.col(ir)};
  }
  p.case_json = annotated_case(p.moved.landmarks, chest, ann);
  // A phantom is a case the fit accepts: extreme combinations of values that are each in
  // range (a lordosis of 90 deg on a flat thorax puts L5 above L4 in the radiograph) are
  // refused here, with the case parser's own reason, rather than written.
  try {
    parse_case(p.case_json.dump(), "the phantom's case");
  } catch (const InputError& e) {
    throw std::invalid_argument("this combination of values gives a spine that cannot be annotated as a case (" + e.location() + ": " +
                                e.problem() + "); choose less extreme values (for example of --kyphosis and --lordosis)");
  }
}

Phantom make_phantom_here(const PhantomSpec& spec, const ProgressCallback& progress) {
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  if (spec.convex && *spec.convex != "left" && *spec.convex != "right") throw std::invalid_argument("convex side must be left or right");
  for (const PhantomNamedValue& n : phantom_named_values()) {
    const std::optional<double>& v = spec.*n.field;
    if (v && !(*v >= n.lo && *v <= n.hi)) {
      std::ostringstream msg;
      msg << n.key << " must be in [" << n.lo << ", " << n.hi << "]" << (*n.unit ? " " : "") << n.unit << ", got " << *v;
      throw std::invalid_argument(msg.str());
    }
  }
  if (!(spec.noise_mm >= 0.0 && spec.noise_mm <= 10.0)) throw std::invalid_argument("noise_mm must be in [0, 10] mm");
  Random rnd(spec.seed * 0x9E3779B97F4A7C15ull + 0x5DEECE66Dull);
  Phantom p;
  p.spec = spec;
  p.id = spec.id.empty() ? "phantom-" + std::to_string(spec.seed) : spec.id;
  // The draws in the order of the first release, so that a seed keeps its patient.
  draw_anatomy(spec, rnd, p);
  bool mt = true, tll = true;
  SpineDesign d = draw_spine_design(spec, rnd, mt, tll);
  // Quantities drawn since the first release come last, so that a seed keeps its patient.
  p.joint_scales["costotransverse"] = joint_factors(rnd);
  // Lung shear stiffness 1.0 to 2.0 kPa (Mariappan et al. 2011), nu 0.3.
  p.cavity_youngs_modulus = 2.6 * rnd.uniform(1.0, 2.0) * 1e3;
  p.cavity_poisson_ratio = 0.30;


  say("building the truth model (" + spec.resolution + " tissue mesh)");
  const TorsoTemplate rest = truth_rest_template(p);
  // Rest kyphosis and lordosis are the template's; named ones are reached by the design.
  const std::vector<NamedValue> named = named_values(spec, d, mt, tll);
  reproduce(rest, d, named);
  for (size_t c = 0; c < d.curves.size(); ++c) {
    d.curves[c].cobb_deg = d.k[c == 0 ? Knobs::kFirstCobb : Knobs::kSecondCobb];
    d.curves[c].apical_rotation_deg = d.rotation_ratio * d.curves[c].cobb_deg;
  }
  p.curves = d.curves;
  solve_truth(p, rest, spine_pose(rest, d), say);
  measure_truth(p, rest, named);
  annotate_truth(spec, rnd, p);
  return p;
}

}  // namespace

}  // namespace torsomorph
