#pragma once
/// @file
/// The literature values of the template torso's mechanics, each defined once with its
/// source. Dimensions of the bones are in template_generator.cpp beside the code that
/// builds them (with their sources); shared/data/anatomy-reference.md collects them all.

#include <string>

#include "multibody/compliant_joint.h"

namespace torsomorph::literature {

/// An intervertebral joint of the thoracic spine: Koutras et al. 2022, Table 2, thoracic
/// segment: 262, 1720, 262 kN/m; 154, 137, 154 N m/rad (x lateral, y longitudinal, z
/// sagittal; flexion/extension, axial rotation, lateral bending).
inline JointStiffness thoracic_intervertebral() {
  return {Eigen::Vector3d(262e3, 1720e3, 262e3), Eigen::Vector3d(154.0, 137.0, 154.0)};
}
inline const char* const kThoracicIntervertebralSource = "Koutras et al. 2022, Table 2, thoracic segment";

/// An intervertebral joint of the lumbar spine (T12-L1 down to L4-L5): Koutras et al.
/// 2022, Table 2, lumbar segment: 245, 1720, 245 kN/m; 143, 498, 149 N m/rad.
inline JointStiffness lumbar_intervertebral() {
  return {Eigen::Vector3d(245e3, 1720e3, 245e3), Eigen::Vector3d(143.0, 498.0, 149.0)};
}
inline const char* const kLumbarIntervertebralSource = "Koutras et al. 2022, Table 2, lumbar segment";

/// L5 to the sacrum: translation as Table 2's lumbar segment; rotation 126, 481, 132 N m/rad
/// (Schmidt et al. 1998, L5-S1 flexion/extension, axial rotation, lateral bending).
inline JointStiffness lumbosacral() { return {Eigen::Vector3d(245e3, 1720e3, 245e3), Eigen::Vector3d(126.0, 481.0, 132.0)}; }
inline const char* const kLumbosacralSource = "translation: Koutras et al. 2022 Table 2 lumbar; rotation: Schmidt et al. 1998 (L5-S1)";

/// A rib to its vertebra (costovertebral and costotransverse joints as one 6D joint):
/// translation 2e4 N/m (costovertebral: 28 N for 1.1 to 1.6 mm, Lebschy et al. 2024);
/// rotation 0.9 N m/rad for the costovertebral joint alone (0.1 N m for 13.2 deg, Lebschy et
/// al. 2024), five times that where the costotransverse joint adds its ligaments (ribs 1 to
/// 10; an estimate).
inline JointStiffness costovertebral(int rib_level) {
  return {Eigen::Vector3d::Constant(2e4), Eigen::Vector3d::Constant(rib_level <= 10 ? 4.5 : 0.9)};
}
inline std::string costovertebral_source(int rib_level) {
  return rib_level <= 10 ? "Lebschy et al. 2024 (costovertebral), x5 in rotation for the costotransverse joint (estimate)"
                         : "Lebschy et al. 2024 (costovertebral; no costotransverse joint on ribs 11, 12)";
}

/// Soft tissue of the torso (muscle, fat, viscera as one material): 20 kPa, at the soft end
/// of in vivo moduli of subcutaneous tissue and muscle (26 and 62 kPa, Isogai et al. 2022);
/// Poisson ratio 0.45 (0.49 locks linear tetrahedra). docs/materials.md.
inline constexpr double kSoftTissueYoungsModulus = 20e3;  ///< [Pa]
inline constexpr double kSoftTissuePoissonRatio = 0.45;

/// Costal cartilage: 15 MPa (indentation moduli 11 to 15 MPa, Weber et al. 2021); Poisson
/// ratio 0.4 (VIVA+ body model, Iraeus et al. 2020). docs/materials.md.
inline constexpr double kCartilageYoungsModulus = 15e6;  ///< [Pa]
inline constexpr double kCartilagePoissonRatio = 0.40;

}  // namespace torsomorph::literature
