#include "experiments/fit.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.h"
#include "core/so3.h"
#include "coupling/newton_solver.h"
#include "experiments/case_file.h"
#include "experiments/metrics.h"
#include "experiments/model_output.h"
#include "experiments/output_dir.h"
#include "experiments/solver_json.h"
#include "experiments/svg.h"
#include "experiments/targets.h"
#include "experiments/template_io.h"
#include "experiments/template_scaling.h"
#include "experiments/template_svg.h"
#include "experiments/torso_model.h"
#include "meshing/template_generator.h"

namespace torsomorph {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kM = 1e-3;  // metres per millimetre

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string fixed(double v, int d = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

// The pose of every bone of `tpl` (rest, mm) moved to configuration q, as a template copy
// whose surfaces and landmarks are where the fit put them.
TorsoTemplate moved_template(const TorsoTemplate& tpl, const Configuration& q) {
  TorsoTemplate t = tpl;
  for (size_t b = 0; b < t.bones.size(); ++b) {
    Pose now = q.body(static_cast<int>(b));
    now.t /= kM;
    const Pose move = now * tpl.bones[b].frame.inverse();
    TemplateBone& bone = t.bones[b];
    bone.frame = now;
    for (int i = 0; i < bone.surface.num_vertices(); ++i) bone.surface.vertices.col(i) = move.apply(bone.surface.vertices.col(i));
  }
  t.landmarks = moved_landmarks(tpl, q);
  t.tissue.skin = TriangleMesh{};
  t.tissue.regions.clear();
  return t;
}

// Template materials take the parameters' values by name.
void set_materials(TorsoTemplate& t, const FitParams& p) {
  for (TissueMaterial& m : t.tissue.materials) {
    if (m.name == "soft_tissue") m = {m.name, p.soft_tissue_youngs_modulus, p.soft_tissue_poisson_ratio};
    if (m.name == "costal_cartilage") m = {m.name, p.cartilage_youngs_modulus, p.cartilage_poisson_ratio};
  }
}

std::string convex(int side) { return side > 0 ? "left" : (side < 0 ? "right" : "none"); }

}  // namespace

void check_template_for_fit(const TorsoTemplate& t, const CaseFile& c, bool soft_tissue, const std::string& file) {
  auto need_bone = [&](const std::string& name, const std::string& kind) {
    const int b = t.bone_index(name);
    if (b < 0) throw InputError(file, "bones", "the fit needs a bone named '" + name + "' (kind " + kind + "); bones are matched by name");
    if (t.bones[static_cast<size_t>(b)].kind != kind) {
      throw InputError(file, "bones", "bone '" + name + "' must be of kind " + kind + ", is " + t.bones[static_cast<size_t>(b)].kind);
    }
  };
  auto need_landmark = [&](const std::string& name, bool normal) {
    const Landmark* l = t.landmark(name);
    if (!l) throw InputError(file, "landmarks", "the fit needs landmark '" + name + "'");
    if (normal && !(l->normal.squaredNorm() > 0.5)) throw InputError(file, "landmarks", "landmark '" + name + "' needs a unit normal");
  };
  for (const std::string& v : template_vertebra_names()) {
    need_bone(v, "vertebra");
    need_landmark(v + ".center", false);
    need_landmark(v + ".upper_endplate", true);
    need_landmark(v + ".lower_endplate", true);
  }
  need_bone("pelvis", "pelvis");
  for (const char* l : {"pelvis.S1", "pelvis.iliac_crest_left", "pelvis.iliac_crest_right"}) need_landmark(l, false);
  if (c.rib_cage_width) {
    for (const char* side : {"rib_L", "rib_R"}) need_bone(side + std::to_string(c.rib_cage_width->level), "rib");
  }
  if (soft_tissue && t.tissue.mesh.num_tets() == 0) {
    throw InputError(file, "tissue", "the template has no soft tissue: pass --no-soft-tissue to fit bones and joints only");
  }
  for (size_t i = 0; i < t.tissue.materials.size(); ++i) {
    const std::string& n = t.tissue.materials[i].name;
    if (n != "soft_tissue" && n != "costal_cartilage") {
      throw InputError(file, "materials[" + std::to_string(i) + "].name",
                       "is '" + n + "': the fit sets the materials soft_tissue and costal_cartilage from its parameters, no others");
    }
  }
}

Pose FitResult::bone_pose_mm(const std::string& bone) const {
  Pose X = solution.body(model->bone(bone));
  X.t /= kM;
  return X;
}

FitResult fit(const CaseFile& c, const TorsoTemplate& tpl, const FitParams& params, const FitSettings& settings) {
  check_template_for_fit(tpl, c, settings.soft_tissue, "the template");
  FitResult r;
  r.input = c;
  r.params = params;
  r.targets = build_targets(c);
  const Targets& tg = r.targets;
  r.assumptions = tg.assumptions;
  r.warnings = tg.warnings;
  TorsoTemplate base = tpl;
  set_materials(base, params);

  auto t0 = Clock::now();
  // ---- Global scale (section 3.1) and placement ------------------------------------------
  const std::vector<std::string> levels = c.levels();
  auto template_centre = [&](const std::string& l) { return base.landmark(l + ".center")->position; };
  double s_long = 1.0;
  {
    // T1-L5 distance, or the span of the highest and lowest frontal levels; projected like
    // the target (frontal only when a sagittal position is missing).
    std::string top = "T1", bottom = "L5";
    if (!tg.t1_l5_length_mm) {
      top = levels.front();
      bottom = levels.back();
    }
    const VertebraTarget &a = tg.vertebrae.at(top), &b = tg.vertebrae.at(bottom);
    const bool three_d = a.sagittal && b.sagittal;
    Eigen::Vector3d dt = a.position - b.position, dm = template_centre(top) - template_centre(bottom);
    if (!three_d) dt.z() = dm.z() = 0.0;
    s_long = dt.norm() / dm.norm();
  }
  double s_trans = s_long;
  if (tg.rib_cage_width_mm) s_trans = *tg.rib_cage_width_mm / template_rib_cage_width(base, tg.rib_cage_level);
  const Eigen::Vector3d scale(s_trans, s_long, s_long);
  // L5 (or the lowest annotated vertebra) on its target; unknown depth keeps the template's.
  const std::string anchor = tg.vertebrae.count("L5") && tg.vertebrae.at("L5").frontal ? "L5" : levels.back();
  if (anchor != "L5") r.assumptions.push_back("L5 is not annotated: the template is placed by " + anchor);
  const Eigen::Vector3d scaled_anchor = scale.cwiseProduct(template_centre(anchor));
  Eigen::Vector3d offset = tg.vertebrae.at(anchor).position - scaled_anchor;
  if (!tg.vertebrae.at(anchor).sagittal) offset.z() = 0.0;
  r.placed = scaled_template(base, scale, offset);
  r.scales = {s_trans, s_long, s_long, offset, anchor};
  const TorsoTemplate& placed = r.placed;
  r.model = std::make_unique<TorsoModel>(placed, TorsoModelOptions{.soft_tissue = settings.soft_tissue,
                                                                   .joint_stiffness_scale = params.joint_stiffness_scale});
  TorsoModel& model = *r.model;
  r.model_s = since(t0);

  // ---- Target springs (section 3.2) ------------------------------------------------------
  std::set<int> apex, neighbour;
  for (const TargetCurve& c : tg.curves) {
    if (c.cobb_deg < params.apex_min_cobb_deg) continue;
    const int a = level_index(c.apex);
    apex.insert(a);
    neighbour.insert(a - 1);
    neighbour.insert(a + 1);
  }
  for (const auto& [level, v] : tg.vertebrae) {
    const int bone = model.bone(level);
    const int li = level_index(level);
    WeightRow w = apex.count(li) ? params.apex
                  : neighbour.count(li) ? params.apex_neighbour
                  : li <= 5 ? params.upper_thoracic
                            : params.other;
    const Landmark* up = placed.landmark(level + ".upper_endplate");
    double phi = v.frontal_tilt_deg, psi = v.sagittal_tilt_deg;
    Eigen::Vector3d x = v.position;
    if (!v.frontal) {
      w.translation.x() = 0.0;
      w.rotation.z() = 0.0;
      phi = frontal_tilt_deg(up->normal);
      x.x() = placed.landmark(level + ".center")->position.x();
    }
    if (!v.sagittal) {
      w.translation.z() = 0.0;
      w.rotation.x() = 0.0;
      psi = sagittal_tilt_deg(up->normal);
      x.z() = placed.landmark(level + ".center")->position.z();
    }
    Pose target;
    target.R = orientation_from(endplate_normal(phi, psi), v.axial_rotation_deg);
    target.t = kM * x;
    model.targets().add(level, Frame{bone, Pose{}}, target, TargetWeights{w.translation, w.rotation});
  }
  if (tg.pelvis.s1 || tg.pelvis.lateral_rotation_deg) {
    const int pelvis = model.bone("pelvis");
    const Pose& rest = model.rest().body(pelvis);
    // A frame on the pelvis with world axes at rest, so that the weights act along the
    // body's anatomical axes (lateral rotation about the anteroposterior axis).
    Frame f{pelvis, Pose{rest.R.transpose(), Eigen::Vector3d::Zero()}};
    WeightRow w = params.pelvis;
    Pose target{Eigen::Matrix3d::Identity(), rest.t};
    if (tg.pelvis.s1) {
      Eigen::Vector3d s1 = *tg.pelvis.s1;
      if (!tg.pelvis.s1_sagittal) {
        s1.z() = placed.landmark("pelvis.S1")->position.z();
        w.translation.z() = 0.0;
      }
      target.t = kM * s1;
    } else {
      w.translation.setZero();
    }
    if (tg.pelvis.lateral_rotation_deg) {
      const Eigen::Vector3d d = placed.landmark("pelvis.iliac_crest_left")->position - placed.landmark("pelvis.iliac_crest_right")->position;
      const double now = std::atan2(d.y(), d.x()) / kDeg;
      target.R = exp_so3(Eigen::Vector3d(0.0, 0.0, (*tg.pelvis.lateral_rotation_deg - now) * kDeg));
    } else {
      w.rotation.setZero();
    }
    model.targets().add("pelvis", f, target, TargetWeights{w.translation, w.rotation});
  }

  // ---- Solve (section 3.4) ---------------------------------------------------------------
  NewtonOptions solver = params.solver;
  solver.on_iteration = settings.on_iteration;
  r.solution = model.rest();
  if (settings.on_phase) {
    settings.on_phase("solving " + std::to_string(r.solution.layout().size()) + " unknowns" +
                      (model.tissue() ? " (" + std::to_string(model.tissue()->elasticity().num_elements()) + " tetrahedra)"
                                      : " (no soft tissue)"));
  }
  r.report = newton_solve(model.energies(), r.solution, solver);

  // ---- Metrics ---------------------------------------------------------------------------
  t0 = Clock::now();
  r.moved = moved_template(placed, r.solution);
  std::map<std::string, const TriangleMesh*> surfaces;
  for (const TemplateBone& b : r.moved.bones) surfaces[b.name] = &b.surface;
  r.metrics = measure(r.moved.landmarks, surfaces);
  for (int i = 0; i < model.targets().size(); ++i) {
    const Vector6d res = model.targets().residual(r.solution, i);
    const TargetWeights w = model.targets().weights(i);
    r.residuals.push_back({model.targets().element(i).name, res.head<3>().norm() / kM, res.tail<3>().norm() / kDeg, w.translation,
                           w.rotation});
  }
  for (const auto& [name, measured] : c.measurements) {
    if (const std::optional<double> v = r.metrics.value(name)) r.comparison.push_back({name, *v, measured});
  }
  r.metrics_s = since(t0);
  return r;
}

fs::path write_fit_result(const FitResult& r, const FitSources& sources, OutputDir& out) {
  const auto t0 = Clock::now();
  const TorsoModel& model = *r.model;
  std::vector<std::string> assumptions = r.assumptions;
  std::vector<TriangleMesh> rest_surfaces;
  std::vector<Pose> rest_poses;
  for (const TemplateBone& b : r.placed.bones) {
    TriangleMesh m = b.surface;
    m.vertices *= kM;
    rest_surfaces.push_back(m);
    rest_poses.push_back(Pose{b.frame.R, kM * b.frame.t});
  }
  PolyData bones = bones_polydata(rest_surfaces, rest_poses, r.solution);
  write_vtp(out.file("bones.vtp"), bones);
  std::vector<PvdEntry> pvd = {{"bones.vtp", 0.0, 0, "bones"}};
  if (model.tissue()) {
    write_vtu(out.file("tissue.vtu"), tissue_grid(*model.tissue(), r.solution));
    pvd.push_back({"tissue.vtu", 0.0, 1, "tissue"});
  }
  {
    // Targets: one line per spring from the fitted frame to its target, and both points.
    PolyData d;
    const int n = model.targets().size();
    d.points.resize(3, 2 * n);
    d.lines.resize(2, n);
    Eigen::Matrix3Xd axis_y(3, 2 * n);
    Eigen::VectorXd kind(2 * n), terr(n), rerr(n);
    for (int i = 0; i < n; ++i) {
      const auto& e = model.targets().element(i);
      const Pose fitted = body_pose(r.solution, e.a.body) * e.a.X_BF;
      const Pose target = e.b.X_BF;
      d.points.col(2 * i) = target.t / kM;
      d.points.col(2 * i + 1) = fitted.t / kM;
      axis_y.col(2 * i) = target.R.col(1);
      axis_y.col(2 * i + 1) = fitted.R.col(1);
      kind(2 * i) = 0;
      kind(2 * i + 1) = 1;
      d.lines.col(i) = Eigen::Vector2i(2 * i, 2 * i + 1);
      const Vector6d res = model.targets().residual(r.solution, i);
      terr(i) = res.head<3>().norm() / kM;
      rerr(i) = res.tail<3>().norm() / kDeg;
    }
    d.point_data = {DataField::scalar("fitted", kind, true), DataField::vectors("superior_axis", axis_y)};
    d.cell_data = {DataField::scalar("translation_error_mm", terr), DataField::scalar("rotation_error_deg", rerr)};
    write_vtp(out.file("targets.vtp"), d);
    pvd.push_back({"targets.vtp", 0.0, 2, "targets"});
  }
  {
    PolyData d;
    const int n = model.joints().size();
    d.points.resize(3, n);
    d.vertex_cells = true;
    Eigen::VectorXd energy(n), trans(n), rot(n);
    for (int i = 0; i < n; ++i) {
      d.points.col(i) = world_pose(r.solution, model.joints().element(i).a).t / kM;
      energy(i) = model.joints().element_energy(r.solution, i);
      const Vector6d res = model.joints().residual(r.solution, i);
      trans(i) = res.head<3>().norm() / kM;
      rot(i) = res.tail<3>().norm() / kDeg;
    }
    d.point_data = {DataField::scalar("energy_J", energy), DataField::scalar("translation_mm", trans),
                    DataField::scalar("rotation_deg", rot)};
    d.cell_data = {DataField::scalar("energy_J", energy)};
    write_vtp(out.file("joints.vtp"), d);
    pvd.push_back({"joints.vtp", 0.0, 3, "joints"});
  }
  write_pvd(out.file("model.pvd"), pvd);
  out.write("convergence.csv", convergence_csv(r.report));

  // Pictures: the fitted bones with the annotated centres (red) and target frames (green).
  for (bool frontal : {true, false}) {
    SvgCanvas svg;
    svg.title(std::string(frontal ? "frontal" : "sagittal") + " view of the fit: bones, targets (green), annotated centres (red)" +
              (r.report.converged ? "" : " - NOT CONVERGED"));
    // The radiograph behind, when the case names one: pixel (u, v) lands on the model
    // point the targets were built with.
    const RadiographCalibration* cal = frontal ? &r.input.frontal : (r.input.sagittal ? &*r.input.sagittal : nullptr);
    if (cal && !cal->image.empty()) {
      const fs::path img = fs::absolute(r.input.path).parent_path() / cal->image;
      int w = 0, h = 0;
      if (image_size(img.string(), w, h)) {
        const double s = cal->mm_per_px;
        // Drawn x is +x (frontal) or -z (sagittal); the image's u axis maps to direction * x or * z.
        const bool mirror = frontal ? cal->direction < 0 : cal->direction > 0;
        const double top = frontal ? 0.0 : r.targets.sagittal_offset_mm;
        svg.image(data_uri(img.string()), Eigen::Vector2d(mirror ? -w * s : 0.0, top), Eigen::Vector2d(w * s, h * s), mirror);
      } else {
        assumptions.push_back(std::string(frontal ? "frontal" : "sagittal") + " image " + display_path(img) +
                              " is missing or not a PNG/JPEG: drawn without it");
      }
    }
    draw_template(svg, r.moved, frontal);
    for (const auto& [level, v] : r.targets.vertebrae) {
      if (frontal ? !v.frontal : !v.sagittal) continue;
      const Eigen::Vector2d c = svg_projection(v.position, frontal);
      svg.circle(c, 2.0, "#d7191c");
      const Eigen::Vector3d axis = v.R.col(frontal ? 0 : 2);
      svg.polyline({svg_projection(v.position - 20.0 * axis, frontal), svg_projection(v.position + 20.0 * axis, frontal)}, "#1a9641", 1.0);
    }
    out.write(frontal ? "frontal.svg" : "sagittal.svg", svg.str(20.0, 2.0));
  }

  json targets_json = json::array();
  for (const TargetResidual& t : r.residuals) {
    targets_json.push_back({{"name", t.name},
                            {"translation_error_mm", t.translation_error_mm},
                            {"rotation_error_deg", t.rotation_error_deg},
                            {"weights", {{"translation_N_per_m", {t.translation_weight.x(), t.translation_weight.y(), t.translation_weight.z()}},
                                         {"rotation_Nm_per_rad", {t.rotation_weight.x(), t.rotation_weight.y(), t.rotation_weight.z()}}}}});
  }
  json curves = json::array();
  for (const TargetCurve& c : r.targets.curves) {
    curves.push_back({{"region", c.region}, {"upper_end", c.upper_end}, {"lower_end", c.lower_end}, {"apex", c.apex},
                      {"neutral", {c.neutral_upper, c.neutral_lower}}, {"cobb_deg", c.cobb_deg},
                      {"convex_side", convex(c.convex_side)},
                      {"source", c.detected ? "detected" : "annotated"},
                      {"apical_axial_rotation_deg", kApicalRotationPerCobb * c.cobb_deg * c.convex_side}});
  }
  json comparison = json::object();
  for (const MetricComparison& m : r.comparison) {
    comparison[m.name] = {{"model", m.model}, {"measured", m.measured}, {"error", m.error()}, {"abs_error", std::abs(m.error())}};
  }
  const json flat = values_json(r.metrics);
  json out_json;
  out_json["format"] = "torsomorph-fit/1";
  out_json["case"] = {{"file", display_path(fs::absolute(r.input.path))}, {"id", r.input.id}};
  out_json["metrics"] = flat;
  out_json["model_curves"] = curves_json(r.metrics);
  out_json["case_curves"] = curves;
  out_json["comparison"] = comparison;
  out_json["targets"] = targets_json;
  out_json["scales"] = {{"transversal", r.scales.transversal}, {"longitudinal", r.scales.longitudinal}, {"sagittal", r.scales.sagittal},
                        {"placement_offset_mm", {r.scales.placement_offset_mm.x(), r.scales.placement_offset_mm.y(), r.scales.placement_offset_mm.z()}},
                        {"placed_by", r.scales.placed_by}};
  out_json["sagittal_alignment"] = {{"offset_mm", r.targets.sagittal_offset_mm}, {"rms_mm", r.targets.sagittal_rms_mm}};
  out_json["model"] = {{"soft_tissue", model.tissue() != nullptr},
                       {"template", sources.template_description},
                       {"bones", r.placed.bones.size()}, {"joints", model.joints().size()},
                       {"tetrahedra", model.tissue() ? model.tissue()->elasticity().num_elements() : 0}};
  out_json["warnings"] = r.warnings;
  out_json["params"] = to_json(r.params);
  out_json["solver"] = to_json(r.report);
  const double output_s = since(t0);
  // total: every phase of the fit (case reading and checks take milliseconds).
  out_json["timing"] = {{"template_s", sources.template_s}, {"model_s", r.model_s}, {"solve_s", r.report.time_total},
                        {"metrics_and_output_s", r.metrics_s + output_s},
                        {"total_s", sources.template_s + r.model_s + r.report.time_total + r.metrics_s + output_s}};
  out_json["assumptions"] = assumptions;
  out.write("metrics.json", out_json.dump(2, ' ', false, json::error_handler_t::replace) + "\n");

  // r.report.md
  std::ostringstream md;
  md << "# torsomorph fit" << (r.input.id.empty() ? "" : " of " + r.input.id) << "\n\n";
  md << (r.report.converged ? "Converged" : "**Did not converge**") << " (" << r.report.status << ") after " << r.report.iterations
     << " Newton iterations in " << fixed(r.report.time_total, 2) << " s; "
     << (r.model->tissue() ? std::to_string(r.model->tissue()->elasticity().num_elements()) + " tetrahedra of soft tissue" : "no soft tissue")
     << ".\n\nScales: transversal " << fixed(r.scales.transversal, 3) << ", longitudinal and sagittal " << fixed(r.scales.longitudinal, 3) << ".\n\n";
  if (!comparison.empty()) {
    md << "| metric | model | measured | error |\n|---|---|---|---|\n";
    for (auto it = comparison.begin(); it != comparison.end(); ++it) {
      md << "| " << it.key() << " | " << fixed(it.value()["model"]) << " | " << fixed(it.value()["measured"]) << " | "
         << fixed(it.value()["error"]) << " |\n";
    }
    md << "\n";
  }
  md << "## Model metrics\n\n| metric | value |\n|---|---|\n";
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    if (it.value().is_number()) md << "| " << it.key() << " | " << fixed(it.value()) << " |\n";
  }
  md << "\n## Curves of the case\n\n";
  for (const json& c : curves) {
    md << "- " << c["region"].get<std::string>() << ": " << c["upper_end"].get<std::string>() << " to "
       << c["lower_end"].get<std::string>() << ", apex " << c["apex"].get<std::string>() << ", Cobb " << fixed(c["cobb_deg"])
       << " deg, convex " << c["convex_side"].get<std::string>() << " (" << c["source"].get<std::string>() << ")\n";
  }
  md << "\n## Assumptions\n\n";
  for (const std::string& a : assumptions) md << "- " << a << "\n";
  if (!r.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const std::string& w : r.warnings) md << "- " << w << "\n";
  }
  out.write("report.md", md.str());

  return out.commit(r.report.converged ? "" : kNotConvergedSuffix);
}

int run_fit(const FitOptions& o) {
  auto say = [&](const std::string& s) {
    if (!o.quiet) std::fprintf(stderr, "fit: %s\n", s.c_str());
  };
  // ---- Input (errors here leave nothing behind) -----------------------------------------
  const CaseFile cs = read_case(o.case_file);
  // The result folder is checked and its staging folder made before any work.
  OutputOptions out_options;
  out_options.command = "fit";
  out_options.inputs = {o.case_file};
  if (o.template_dir) out_options.inputs.push_back(*o.template_dir);
  if (o.params_file) out_options.inputs.push_back(*o.params_file);
  out_options.alternative_suffixes = {kNotConvergedSuffix};
  OutputDir dir(o.out, out_options);

  const auto t0 = Clock::now();
  TorsoTemplate base;
  FitSources sources;
  if (o.template_dir) {
    base = read_template(*o.template_dir);
    check_template_for_fit(base, cs, o.soft_tissue, display_path(*o.template_dir / "template.json"));
    sources.template_description = display_path(fs::absolute(*o.template_dir));
  } else {
    TemplateParameters tp;
    tp.resolution = o.resolution;
    base = generate_template(tp, o.soft_tissue, [&](const std::string& phase) { say("template: " + phase); });
    sources.template_description = "built-in " + o.resolution;
  }
  sources.template_s = since(t0);

  FitSettings settings;
  settings.soft_tissue = o.soft_tissue;
  settings.on_phase = say;
  if (!o.quiet) {
    settings.on_iteration = [](const NewtonIteration& it) {
      std::fprintf(stderr, "\rfit: newton %3d  E = %.6e J  |g| = %.3e  step %.3g   ", it.iteration, it.energy, it.gradient_norm, it.step);
    };
  }
  const FitResult r = fit(cs, base, o.params, settings);
  if (!o.quiet) std::fprintf(stderr, "\n");
  const fs::path dest = write_fit_result(r, sources, dir);

  if (!o.quiet) {
    std::printf("fit: %s after %d Newton iterations (%.2f s in all); results in %s\n", r.report.status.c_str(), r.report.iterations,
                since(t0) + 0.0, display_path(dest).c_str());
  }
  if (!r.converged()) {
    std::fprintf(stderr, "torsomorph fit: the solve did not converge (%s); partial result in %s\n", r.report.status.c_str(),
                 display_path(dest).c_str());
    return 3;
  }
  return 0;
}

}  // namespace torsomorph
