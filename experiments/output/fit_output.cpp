#include "experiments/output/fit_output.h"

#include <algorithm>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/units.h"
#include "anatomy/template_svg.h"
#include "core/input_file.h"
#include "core/parallel.h"
#include "core/svg.h"
#include "coupling/newton_solver.h"
#include "experiments/output/model_output.h"
#include "experiments/output/provenance.h"
#include "experiments/output/solver_json.h"
#include "meshing/vtk_io.h"

namespace torsomorph {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;


using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string fixed(double v, int d = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

constexpr const char* kAnnotatedColour = "#e7298a";
constexpr const char* kTargetColour = "#1a9641";

std::string convex(int side) { return side > 0 ? "left" : (side < 0 ? "right" : "none"); }

}  // namespace

std::vector<std::string> distinct_folder_names(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  std::set<std::string> taken;
  for (const std::string& n : names) {
    std::string s = n.substr(0, 200);
    for (char& c : s) {
      if (c == '/' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';
    }
    if (s.empty() || s.front() == '.') s = "_" + s;
    std::string name = s;
    for (int k = 2; taken.count(name); ++k) name = s + "-" + std::to_string(k);
    taken.insert(name);
    out.push_back(name);
  }
  return out;
}

FitSources built_in_sources(const TorsoTemplate& tpl, const std::string& resolution, double template_s) {
  return FitSources{"built-in " + resolution, template_s, template_digest(tpl)};
}

fs::path write_fit_result_into(const FitResult& r, const FitSources& sources, const fs::path& folder, const fs::path& case_file,
                               const std::string& option) {
  OutputOptions options;
  options.command = "fit";
  options.option = option;
  if (!case_file.empty()) options.inputs = {case_file};
  options.alternative_suffixes = {kNotConvergedSuffix};
  options.derived_files = {"front.png", "side.png"};
  OutputDir dir(folder, options);
  return write_fit_result(r, sources, dir);
}

namespace {

// Named points of landmarks.vtp: the annotated centres (z from the model where the sagittal
// view lacks them), the targets, then the template's landmarks on the fitted model.
std::vector<NamedPoint> named_points(const FitResult& r) {
  std::vector<NamedPoint> points;
  for (const std::string& level : r.input.levels()) {
    const auto v = r.targets.vertebrae.find(level);
    if (v == r.targets.vertebrae.end() || !(v->second.frontal || v->second.sagittal)) continue;
    const bool both = v->second.frontal && v->second.sagittal;
    points.push_back({level + ".center", both ? "annotated" : (v->second.frontal ? "annotated_frontal_only" : "annotated_sagittal_only"), level,
                      v->second.position});
  }
  if (r.targets.pelvis.s1) points.push_back({"pelvis.S1", r.targets.pelvis.s1_sagittal ? "annotated" : "annotated_frontal_only", "pelvis", *r.targets.pelvis.s1});
  // Targets in bone order, named as the point they pull: a vertebra's frame origin is its
  // body centre (T7.center, as annotated); the pelvis's frame is named pelvis.frame.
  std::vector<std::pair<int, int>> order;
  for (int i = 0; i < r.target_springs.size(); ++i) order.emplace_back(r.target_springs.element(i).a.body, i);
  std::sort(order.begin(), order.end());
  for (const auto& [body, i] : order) {
    const auto& e = r.target_springs.element(i);
    const bool bone_known = body >= 0 && body < static_cast<int>(r.placed.bones.size());
    const TemplateBone* bone = bone_known ? &r.placed.bones[static_cast<size_t>(body)] : nullptr;
    const std::string name = bone ? bone->name + (bone->kind == BoneKind::kVertebra ? ".center" : ".frame") : e.name;
    points.push_back({name, "target", bone ? bone->name : "", e.b.X_BF.t / kMillimetre});
  }
  return points;
}

// frontal.svg and sagittal.svg: the fitted bones, the deformed skin and cartilage, the
// annotated centres and the target frames' superior axes, over the radiographs the case names
// (a missing one is drawn without, and said in `assumptions`).
void write_pictures(const FitResult& r, const TissueSurfaces& surfaces, const OutputDir& out, std::vector<std::string>& assumptions) {
  const TorsoModel& model = *r.model;
  TorsoTemplate drawn = r.moved;
  drawn.tissue.skin = TriangleMesh{surfaces.skin.points, surfaces.skin.triangles};
  if (surfaces.cartilage.triangles.cols() > 0) {
    drawn.tissue.regions.push_back({"costal_cartilage", material_index(drawn.tissue, MaterialRole::kCostalCartilage), "", "",
                                    TriangleMesh{surfaces.cartilage.points, surfaces.cartilage.triangles}});
  }
  for (bool frontal : {true, false}) {
    SvgCanvas svg;
    svg.title(std::string(frontal ? "frontal" : "sagittal") + " view of the fit" + (r.input.id.empty() ? "" : " of " + r.input.id) +
              (model.tissue() ? "" : " (no soft tissue)") + (r.report.converged ? "" : " - NOT CONVERGED"));
    // The radiograph behind, when the case names one: pixel (u, v) lands on the model
    // point the targets were built with.
    const RadiographCalibration* cal = frontal ? &r.input.frontal : (r.input.sagittal ? &*r.input.sagittal : nullptr);
    bool radiograph = false;
    if (cal && !cal->image.empty()) {
      const fs::path img = fs::absolute(r.input.path).parent_path() / cal->image;
      int w = 0, h = 0;
      if (image_size(img.string(), w, h)) {
        const double s = cal->mm_per_px;
        // Drawn x is +x (frontal) or -z (sagittal); the image's u axis maps to direction * x or * z.
        const bool mirror = frontal ? cal->direction < 0 : cal->direction > 0;
        const double top = frontal ? 0.0 : r.targets.sagittal_offset_mm;
        svg.image(data_uri(img.string()), Eigen::Vector2d(mirror ? -w * s : 0.0, top), Eigen::Vector2d(w * s, h * s), mirror);
        radiograph = true;
      } else {
        assumptions.push_back(std::string(frontal ? "frontal" : "sagittal") + " image " + display_path(img) +
                              " is missing or not a PNG/JPEG: drawn without it");
      }
    }
    draw_template(svg, drawn, frontal);
    for (const auto& [level, v] : r.targets.vertebrae) {
      if (frontal ? !v.frontal : !v.sagittal) continue;
      const Eigen::Vector2d c = svg_projection(v.position, frontal);
      svg.circle(c, 2.0, kAnnotatedColour);
      const Eigen::Vector3d axis = v.R.col(frontal ? 0 : 2);
      svg.polyline({svg_projection(v.position - 20.0 * axis, frontal), svg_projection(v.position + 20.0 * axis, frontal)}, kTargetColour, 1.0);
    }
    std::vector<SvgLegendEntry> legend = template_legend(drawn);
    legend.push_back({kAnnotatedColour, "annotated vertebral body centres", "dot"});
    legend.push_back({kTargetColour, std::string("target orientation: the vertebra's ") + (frontal ? "left-right" : "anterior-posterior") + " axis", "line"});
    if (radiograph) legend.push_back({"#888888", "the case's radiograph", "area"});
    svg.legend(legend);
    orient(svg, frontal);
    svg.scale_bar(100.0);
    out.write(frontal ? "frontal.svg" : "sagittal.svg", svg.str(20.0, 2.0));
  }
}

// metrics.json: everything the fit measured and how it ran (output_s: the time the outputs
// took so far).
json metrics_json(const FitResult& r, const FitSources& sources, const std::vector<std::string>& assumptions, double output_s) {
  const TorsoModel& model = *r.model;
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
                      {"apical_axial_rotation_deg", c.apical_axial_rotation_deg}});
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
  if (const RigidContactBarrier* k = model.contact()) {
    // The gaps the barrier kept: the closest pair, how many are within their activation
    // distance (holding a contact force), and any whose surfaces cross (none if the solve
    // started clear of contact).
    json closest = nullptr, crossing = json::array();
    double best = std::numeric_limits<double>::infinity();
    int active = 0;
    for (int i = 0; i < k->size(); ++i) {
      const double d = k->distance(r.solution, i);
      if (d < k->activation_distance(i)) ++active;
      if (k->intersecting(r.solution, i)) crossing.push_back(k->pair_name(i));
      if (d < best) {
        best = d;
        closest = {{"pair", k->pair_name(i)}, {"gap_mm", d / kMillimetre}};
      }
    }
    out_json["contact"] = {{"pairs", k->size()}, {"skipped_at_rest", model.contact_pairs_skipped()}, {"closest", closest},
                           {"pairs_within_activation", active}, {"crossing", crossing}};
  }
  out_json["warnings"] = r.warnings;
  out_json["params"] = to_json(r.params);
  out_json["solver"] = r.newton ? to_json(*r.newton) : to_json(r.report);
  out_json["solver"]["status"] = r.status();
  out_json["solver"]["method"] = r.relaxation ? "dynamic relaxation" : "newton";
  if (r.warm_start.tried) {
    const WarmStart& w = r.warm_start;
    out_json["solver"]["warm_start"] = {{"used", w.used}, {"bone_iterations", w.bone_iterations}, {"bones_converged", w.bones_converged},
                                        {"collapsed_elements", w.collapsed_elements}, {"start_energy_J", w.start_energy},
                                        {"rest_energy_J", w.rest_energy}, {"time_s", w.seconds}, {"note", w.note}};
  }
  if (r.relaxation) {
    const RelaxationReport& rr = *r.relaxation;
    out_json["solver"]["relaxation"] = {{"steps", rr.iterations}, {"cg_iterations", rr.cg_iterations}, {"velocity_resets", rr.velocity_resets},
                                        {"time_step_halvings", rr.time_step_halvings}, {"final_scaled_residual", rr.final_residual},
                                        {"time_cg_s", rr.time_solve}};
  }
  // total: every phase of the fit (case reading and checks take milliseconds).
  // The solver's analysis overlaps the warm start: only the wait for its end counts here.
  out_json["timing"] = {{"template_s", sources.template_s}, {"model_s", r.model_s}, {"warm_start_s", r.warm_start.seconds},
                        {"analysis_wait_s", r.analysis_wait_s}, {"solve_s", r.report.time_total}, {"metrics_and_output_s", r.metrics_s + output_s},
                        {"total_s", sources.template_s + r.model_s + r.warm_start.seconds + r.analysis_wait_s + r.report.time_total + r.metrics_s + output_s}};
  out_json["assumptions"] = assumptions;
  out_json["rib_follow"] = rib_follow_json(r.rib_follow);
  out_json["provenance"] = provenance_json(sources.template_digest, parameters_digest(r.params));
  return out_json;
}

// report.md: the same for a person, from the typed result.
std::string report_md(const FitResult& r, const std::vector<std::string>& assumptions, const json& provenance) {
  std::ostringstream md;
  md << "# torsomorph fit" << (r.input.id.empty() ? "" : " of " + r.input.id) << "\n\n";
  // "converged (scaled residual)" reads "Converged (scaled residual)"; a plain "converged" adds nothing.
  std::string why = r.status();
  if (why == "converged") why.clear();
  else if (why.rfind("converged (", 0) == 0 && why.back() == ')') why = why.substr(11, why.size() - 12);
  md << (r.report.converged ? "Converged" : "**Did not converge**") << (why.empty() ? "" : " (" + why + ")") << " after " << r.report.iterations
     << (r.relaxation ? " relaxation steps in "
                      : " Newton iterations (" + std::to_string(r.newton->factorizations) + " Hessian factorizations) in ")
     << fixed(r.report.time_total, 2) << " s; "
     << (r.model->tissue() ? std::to_string(r.model->tissue()->elasticity().num_elements()) + " tetrahedra of soft tissue" : "no soft tissue")
     << ".\n\nScales: transversal " << fixed(r.scales.transversal, 3) << ", longitudinal and sagittal " << fixed(r.scales.longitudinal, 3) << ".\n\n";
  // From the typed result (metrics.json is made from the same values above).
  std::vector<MetricComparison> measured = r.comparison;
  std::sort(measured.begin(), measured.end(), [](const MetricComparison& a, const MetricComparison& b) { return a.name < b.name; });
  if (!measured.empty()) {
    md << "| metric | model | measured | error |\n|---|---|---|---|\n";
    for (const MetricComparison& m : measured) md << "| " << m.name << " | " << fixed(m.model) << " | " << fixed(m.measured) << " | " << fixed(m.error()) << " |\n";
    md << "\n";
  }
  md << "## Model metrics\n\n| metric | value |\n|---|---|\n";
  for (const auto& [name, value] : r.metrics.values) md << "| " << name << " | " << fixed(value) << " |\n";
  md << "\n## Curves of the case\n\n";
  for (const TargetCurve& c : r.targets.curves) {
    md << "- " << c.region << ": " << c.upper_end << " to " << c.lower_end << ", apex " << c.apex << ", Cobb " << fixed(c.cobb_deg)
       << " deg, convex " << convex(c.convex_side) << " (" << (c.detected ? "detected" : "annotated") << ")\n";
  }
  md << "\n## Assumptions\n\n";
  if (assumptions.empty()) md << "None: every annotation the fit uses is in the case.\n";
  for (const std::string& a : assumptions) md << "- " << a << "\n";
  if (!r.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const std::string& w : r.warnings) md << "- " << w << "\n";
  }
  md << "\n## Provenance\n\n" << provenance_markdown(provenance);
  return md.str();
}

}  // namespace

fs::path write_fit_result(const FitResult& r, const FitSources& sources, OutputDir& out) {
  const auto t0 = Clock::now();
  const TorsoModel& model = *r.model;
  std::vector<std::string> assumptions = r.assumptions;
  const std::vector<NamedPoint> points = named_points(r);
  // The model's files and the pictures side by side (each takes tens of milliseconds).
  const TissueSurfaces surfaces = deformed_tissue_surfaces(model, r.solution, kCaseFrame);
  side_by_side(
      [&] {
        const ModelFiles files =
            write_model_files(model, r.target_springs, r.solution, points, kCaseFrame, [&](const std::string& f) { return out.file(f); }, surfaces);
        write_pvd(out.file("model.pvd"), files.pvd);
        out.write("convergence.csv", convergence_csv(r.newton ? *r.newton : NewtonReport{}));

        out.write("view.py", view_script());
        const std::string title = "Newton convergence of the fit" + (r.input.id.empty() ? "" : " of " + r.input.id);
        out.write("convergence.svg", r.newton ? convergence_svg(*r.newton, title)
                                              : no_iterations_svg(r.status(), r.report.iterations, title + " (dynamic relaxation: no Newton iterations)"));
      },
      [&] { write_pictures(r, surfaces, out, assumptions); });
  const json out_json = metrics_json(r, sources, assumptions, since(t0));
  out.write("metrics.json", out_json.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  out.write("report.md", report_md(r, assumptions, out_json["provenance"]));
  return out.commit(r.report.converged ? "" : kNotConvergedSuffix);
}

}  // namespace torsomorph
