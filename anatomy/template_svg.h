#pragma once
/// @file
/// Frontal and sagittal drawings of a template (bones projected), for judging the anatomy.

#include <string>

#include "anatomy/torso_template.h"
#include "core/svg.h"

namespace torsomorph {

/// SVG of the bones projected on the frontal plane (seen from the front: the patient's
/// left on the image right) or the sagittal plane (seen from the patient's left: anterior
/// on the image left), triangles filled per bone kind, with the skin outline if present.
std::string template_svg(const TorsoTemplate& tpl, bool frontal);

/// Draws the template's bones (and skin, cartilage, landmark dots) into a canvas.
void draw_template(SvgCanvas& svg, const TorsoTemplate& tpl, bool frontal);
/// The legend of draw_template's colours for what `tpl` holds.
std::vector<SvgLegendEntry> template_legend(const TorsoTemplate& tpl);
/// The direction labels of a view: frontal R | L, sagittal A | P, superior up.
void orient(SvgCanvas& svg, bool frontal);
/// The projection used by the drawings: frontal (x, y); sagittal (-z, y).
Eigen::Vector2d svg_projection(const Eigen::Vector3d& p, bool frontal);

}  // namespace torsomorph
