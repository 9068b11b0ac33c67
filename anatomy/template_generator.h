#pragma once
/// @file
/// The built-in template torso: a parametric, healthy adolescent female skeleton (T1..L5,
/// pelvis, sternum, 24 ribs), costal cartilage as a stiffer tissue region, joints,
/// landmarks, and the soft tissue between skin and bones. Sources are cited beside each
/// number in template_generator.cpp and summarized in docs/template.md.

#include <functional>
#include <string>

#include "anatomy/torso_template.h"

namespace torsomorph {

/// Progress messages of the long phases ("wrapping bones", "meshing tissue", ...).
using ProgressCallback = std::function<void(const std::string&)>;

/// Generates the skeleton, joints and landmarks, and (unless `with_tissue` is false) the
/// skin and the tetrahedral soft tissue. Deterministic for given parameters.
/// Throws std::invalid_argument for parameters out of range.
TorsoTemplate generate_template(const TemplateParameters& parameters, bool with_tissue = true,
                                const ProgressCallback& progress = {});

/// The vertebra frames T1..L5 of the built-in template at rest [mm] (L5 centre at the
/// origin; x left, y along the superior endplate normal, z anterior), without surfaces.
std::vector<Pose> template_spine_frames(const TemplateParameters& parameters);


}  // namespace torsomorph
