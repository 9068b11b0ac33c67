#pragma once
/// @file
/// Clinical metrics of a torso model (shared/spec/metrics.md), computed on the frontal
/// (x, y) and sagittal (z, y) projections of its landmarks, in mm and degrees.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/configuration.h"
#include "experiments/metric_names.h"
#include "meshing/torso_template.h"

namespace torsomorph {

/// The template's landmarks carried by their bones to configuration q (bone poses in m;
/// template and landmarks in mm; the template is the rest state of q's bodies).
std::vector<Landmark> moved_landmarks(const TorsoTemplate& tpl, const Configuration& q);

/// Frontal tilt atan2(n_x, n_y) and sagittal tilt atan2(n_z, n_y) of a normal made to point
/// superiorly [deg].
double frontal_tilt_deg(Eigen::Vector3d n);
double sagittal_tilt_deg(Eigen::Vector3d n);

/// Every spine and rib metric of metrics.md that the landmarks allow, under their
/// metrics.md names, plus "curves" (ends, apex, Cobb, cobb_lower_endplate_deg). Metrics
/// that cannot be computed are absent.
nlohmann::json compute_metrics(const std::vector<Landmark>& landmarks);

/// The same plus the rib metrics that need the bone surfaces where the model put them
/// (`bones`: name -> surface [mm]): RH_i_mm, RSD_7_12_mm, AVBR.
nlohmann::json compute_metrics(const std::vector<Landmark>& landmarks, const std::map<std::string, const TriangleMesh*>& bones);

}  // namespace torsomorph
