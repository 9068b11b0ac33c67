#pragma once
/// @file
/// Fitting targets from a case (paper section 2.4): 3D positions of vertebrae and pelvis
/// from the two views, orientations from the endplate lines, axial rotation from the
/// curves (52 % of the Cobb angle at the apex, towards the convex side, linear to zero at
/// the neutral vertebrae). Case frame: millimetres, x = patient's left, y = superior,
/// z = anterior, origin where the images put it (the fit moves the template to it).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "experiments/case/case_file.h"

namespace torsomorph {

/// Fraction of the Cobb angle that the apex rotates axially (Takahashi et al. 2007,
/// Easwar et al. 2011, Mao et al. 2012, as used by the paper).
inline constexpr double kApicalRotationPerCobb = 0.52;

struct VertebraTarget {
  std::string level;
  bool frontal = false;             ///< x, y position and lateral tilt known
  bool sagittal = false;            ///< z position and sagittal tilt known
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [mm]; z meaningless when !sagittal
  double frontal_tilt_deg = 0.0;    ///< atan2(n_x, n_y) of the upper endplate normal
  double sagittal_tilt_deg = 0.0;   ///< atan2(n_z, n_y)
  double axial_rotation_deg = 0.0;  ///< about the superior axis, positive turns anterior to the left
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< target orientation (columns: left, superior, anterior)
};

struct PelvisTarget {
  std::optional<Eigen::Vector3d> s1;          ///< S1 centre [mm] (z meaningless without the sagittal view)
  bool s1_sagittal = false;
  std::optional<double> lateral_rotation_deg; ///< of the iliac crest line, positive: left crest higher
};

struct TargetCurve {
  std::string region;
  std::string upper_end, lower_end, apex;
  std::string neutral_upper, neutral_lower;
  double cobb_deg = 0.0;
  int convex_side = 0;               ///< +1 left, -1 right
  bool detected = false;             ///< from the tilts, not annotated
  bool cobb_computed = false;        ///< cobb_deg computed from the endplate lines
};

struct Targets {
  std::map<std::string, VertebraTarget> vertebrae;
  PelvisTarget pelvis;
  std::vector<TargetCurve> curves;
  /// T1 to L5 centre distance, when both are annotated in the frontal view [mm] (3D when
  /// the sagittal view has them too).
  std::optional<double> t1_l5_length_mm;
  std::optional<double> rib_cage_width_mm;
  int rib_cage_level = 6;
  double sagittal_offset_mm = 0.0;   ///< vertical shift that aligns the sagittal view to the frontal
  double sagittal_rms_mm = 0.0;      ///< disagreement of the two views' heights after the shift
  bool has_sagittal = false;
  std::vector<std::string> assumptions;  ///< what the targets had to assume, for the report
  std::vector<std::string> warnings;
};

Targets build_targets(const CaseFile& c);

/// Upper endplate normal (unit, superior) from frontal and sagittal tilts [deg].
Eigen::Vector3d endplate_normal(double frontal_tilt_deg, double sagittal_tilt_deg);
/// Orientation with the given superior axis and axial rotation [deg] about it, the lateral
/// axis as close to the world x as the superior axis allows.
Eigen::Matrix3d orientation_from(const Eigen::Vector3d& superior, double axial_rotation_deg);

}  // namespace torsomorph
