#include "experiments/metrics.h"

#include <cmath>
#include <algorithm>
#include <map>

#include "experiments/case_file.h"
#include "experiments/curves.h"
#include "meshing/template_generator.h"

namespace torsomorph {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Vector3d superior(Eigen::Vector3d n) { return n.y() < 0.0 ? Eigen::Vector3d(-n) : n; }
}  // namespace

double frontal_tilt_deg(Eigen::Vector3d n) {
  n = superior(n);
  return std::atan2(n.x(), n.y()) / kDeg;
}

double sagittal_tilt_deg(Eigen::Vector3d n) {
  n = superior(n);
  return std::atan2(n.z(), n.y()) / kDeg;
}

std::vector<Landmark> moved_landmarks(const TorsoTemplate& tpl, const Configuration& q) {
  std::vector<Landmark> out = tpl.landmarks;
  for (Landmark& l : out) {
    const int b = tpl.bone_index(l.bone);
    if (b < 0) continue;
    const Pose& rest = tpl.bones[static_cast<size_t>(b)].frame;  // mm
    Pose now = q.body(b);
    now.t *= 1e3;  // m -> mm
    const Pose move = now * rest.inverse();
    l.position = move.apply(l.position);
    l.normal = move.R * l.normal;
  }
  return out;
}

nlohmann::json compute_metrics(const std::vector<Landmark>& landmarks) {
  std::map<std::string, const Landmark*> lm;
  for (const Landmark& l : landmarks) lm[l.name] = &l;
  auto has = [&](const std::string& n) { return lm.count(n) > 0; };
  auto p = [&](const std::string& n) { return lm.at(n)->position; };
  auto nrm = [&](const std::string& n) { return lm.at(n)->normal; };
  nlohmann::json m;

  // Curves on the upper endplate tilts T1..L5.
  std::vector<std::string> seq;
  std::vector<double> tilts;
  std::vector<Eigen::Vector2d> centres;
  for (const std::string& v : template_vertebra_names()) {
    if (!has(v + ".upper_endplate") || !has(v + ".center")) continue;
    seq.push_back(v);
    tilts.push_back(frontal_tilt_deg(nrm(v + ".upper_endplate")));
    centres.emplace_back(p(v + ".center").x(), p(v + ".center").y());
  }
  const std::vector<Curve> curves = detect_curves(tilts, centres);
  nlohmann::json cj = nlohmann::json::array();
  double mt = -1.0, tll = -1.0;
  int mt_apex = -1, tll_apex = -1;
  const Curve* main_thoracic = nullptr;
  for (const Curve& c : curves) {
    const std::string& lower = seq[static_cast<size_t>(c.lower)];
    nlohmann::json e = {{"upper_end", seq[static_cast<size_t>(c.upper)]},
                        {"lower_end", lower},
                        {"apex", seq[static_cast<size_t>(c.apex)]},
                        {"cobb_deg", c.cobb_deg},
                        {"convex_side", c.convex_side > 0 ? "left" : (c.convex_side < 0 ? "right" : "none")}};
    if (has(lower + ".lower_endplate")) {
      e["cobb_lower_endplate_deg"] =
          std::abs(tilts[static_cast<size_t>(c.upper)] - frontal_tilt_deg(nrm(lower + ".lower_endplate")));
    }
    cj.push_back(e);
    const int level = level_index(seq[static_cast<size_t>(c.apex)]);
    if (level >= 1 && level <= 10 && c.cobb_deg > mt) mt = c.cobb_deg, mt_apex = c.apex, main_thoracic = &c;
    if (level >= 11 && level <= 15 && c.cobb_deg > tll) tll = c.cobb_deg, tll_apex = c.apex;
  }
  m["curves"] = cj;
  const bool s1 = has("pelvis.S1");
  if (mt >= 0.0) {
    m["MT_Cobb_deg"] = mt;
    if (s1) m["AVT_thorax_mm"] = std::abs(centres[static_cast<size_t>(mt_apex)].x() - p("pelvis.S1").x());
  }
  if (tll >= 0.0) {
    m["TLL_Cobb_deg"] = tll;
    if (s1) m["AVT_lumbar_mm"] = std::abs(centres[static_cast<size_t>(tll_apex)].x() - p("pelvis.S1").x());
  }
  // Sagittal profile.
  if (has("T1.upper_endplate") && has("T12.lower_endplate")) {
    m["TK_deg"] = std::abs(sagittal_tilt_deg(nrm("T1.upper_endplate")) - sagittal_tilt_deg(nrm("T12.lower_endplate")));
  }
  if (has("L1.lower_endplate") && has("L5.upper_endplate")) {
    m["LL_deg"] = std::abs(sagittal_tilt_deg(nrm("L1.lower_endplate")) - sagittal_tilt_deg(nrm("L5.upper_endplate")));
  }
  if (has("L1.upper_endplate") && s1 && lm.at("pelvis.S1")->normal.squaredNorm() > 0.0) {
    m["LL_L1S1_deg"] = std::abs(sagittal_tilt_deg(nrm("L1.upper_endplate")) - sagittal_tilt_deg(nrm("pelvis.S1")));
  }
  if (has("pelvis.iliac_crest_left") && has("pelvis.iliac_crest_right")) {
    const Eigen::Vector3d d = p("pelvis.iliac_crest_left") - p("pelvis.iliac_crest_right");
    m["PLR_deg"] = std::abs(std::atan2(d.y(), d.x()) / kDeg);
  }
  if (has("sternum.notch") && has("T10.center")) {
    m["STNT_y_mm"] = p("sternum.notch").y() - p("T10.center").y();
    m["STNT_x_mm"] = p("sternum.notch").x() - p("T10.center").x();
  }
  // Rib vertebra angles (Mehta), frontal: between the downward axis of vertebra i and the
  // line from the rib's mid-head to its mid-neck.
  for (int i = 1; i <= 12; ++i) {
    std::string v = "T";
    v += std::to_string(i);
    if (!has(v + ".upper_endplate")) continue;
    const Eigen::Vector3d down3 = -superior(nrm(v + ".upper_endplate"));
    const Eigen::Vector2d down(down3.x(), down3.y());
    for (const char* side : {"L", "R"}) {
      const std::string rib = std::string("rib_") + side + std::to_string(i);
      if (!has(rib + ".head") || !has(rib + ".neck")) continue;
      const Eigen::Vector3d d3 = p(rib + ".neck") - p(rib + ".head");
      const Eigen::Vector2d d(d3.x(), d3.y());
      const double angle = std::acos(std::clamp(down.normalized().dot(d.normalized()), -1.0, 1.0)) / kDeg;
      m[std::string("RVA_") + side + std::to_string(i) + "_deg"] = angle;
    }
    // RVAD: concave side minus convex side of the main thoracic curve.
    if (main_thoracic && m.contains("RVA_L" + std::to_string(i) + "_deg") && m.contains("RVA_R" + std::to_string(i) + "_deg")) {
      const double l = m["RVA_L" + std::to_string(i) + "_deg"], r = m["RVA_R" + std::to_string(i) + "_deg"];
      if (main_thoracic->convex_side != 0) m["RVAD_" + std::to_string(i) + "_deg"] = main_thoracic->convex_side < 0 ? l - r : r - l;
    }
  }
  return m;
}

}  // namespace torsomorph
