#pragma once
/// @file
/// Self-describing VTK data of a template torso, at rest or moved: names beside every id,
/// a unit for every array, the coordinate frame. The convention (docs/outputs.md):
/// - an array's name ends with its unit (`_mm`, `_deg`, `_J`, `_J_per_m3`) unless it is
///   dimensionless, an index or a name;
/// - field data `array_name`, `array_unit` and `array_meaning` (three string arrays of equal
///   length) list every point, cell and field array of the file with its unit ("1" for
///   dimensionless, "index", "name", "text") and what it means;
/// - field data `frame` names the coordinate frame of the points, `length_unit` is "mm";
/// - an id array (`bone_id`, `region_id`, ...) comes with a string array of the names it
///   indexes in field data (`bone_names`, `region_names`, ...) and, per cell or point,
///   the name itself (`bone_name`, `region_name`, ...).

#include <string>
#include <utility>
#include <vector>

#include "anatomy/torso_template.h"
#include "meshing/vtk_io.h"

namespace torsomorph {

/// The frame of a template's own files.
extern const char* const kTemplateFrame;

/// Adds one array to the table of arrays of `f`.
void describe_array(FieldData& f, const std::string& name, const std::string& unit, const std::string& meaning);
/// An entry of the table of arrays: name, unit, meaning.
struct ArrayDescription {
  std::string name, unit, meaning;
};
/// Adds several arrays to the table of arrays of `f`.
void describe_arrays(FieldData& f, const std::vector<ArrayDescription>& arrays);
/// Sets `frame` and `length_unit` (mm) and describes them.
void describe_frame(FieldData& f, const std::string& frame);
/// Names of the arrays of `d` (point, cell and field) missing from its table of arrays.
std::vector<std::string> undescribed_arrays(const PolyData& d);
std::vector<std::string> undescribed_arrays(const TetGrid& g);

/// The bones of `rest` (mm) moved by `poses` (one X_WB per bone, mm; the rest frames for the
/// rest state). Cell data bone_id, bone_name, bone_kind; point data displacement_mm,
/// rest_position_mm; field data bone_names, bone_kinds.
PolyData bones_polydata(const TorsoTemplate& rest, const std::vector<Pose>& poses, const std::string& frame);

/// The tissue mesh of `rest` with its nodes at `nodes_mm` (the mesh's node order). Point
/// data displacement_mm, rest_position_mm, embedded_bone_id (-1: a free node),
/// embedded_bone_name ("free"); cell data region_id, region_name (the material); field data
/// bone_names, region_names.
TetGrid tissue_grid(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::string& frame);

/// A surface of the template carried by the tissue nodes at `nodes_mm` (the mesh's node
/// order) and the bones at `bone_poses_mm` (X_WB per bone, mm): the template's skin, or its
/// costal cartilage bars (the regions' surfaces), each vertex embedded at rest in the
/// tetrahedron or bone that holds it (surface_embedding.h), so that the smooth template
/// surface deforms with the tissue. A template without a skin surface or cartilage regions
/// gets the faces of the mesh instead: its outer boundary (the bones' cores left out) or the
/// boundary of the cartilage tetrahedra; one whose mesh has no cartilage tetrahedra gets no
/// cartilage surface. Point data displacement_mm, rest_position_mm;
/// cartilage also cell data cartilage_id and cartilage_name with field data cartilage_names.
enum class TissueSurface { skin, cartilage };
PolyData tissue_surface(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm,
                        TissueSurface which, const std::string& frame);

/// Both surfaces: skin, cartilage.
std::pair<PolyData, PolyData> tissue_surfaces(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm,
                                              const std::string& frame);

/// A named point: an anatomical landmark, an annotated centre, a target.
struct NamedPoint {
  std::string name;  ///< e.g. "T7.center", "rib_L6.head"
  std::string role;  ///< e.g. "annotated", "target", "fitted", "template"
  std::string bone;  ///< the bone it belongs to, or ""
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
};
/// One vertex cell per point. Point data landmark_name, bone_name, role_name, role_id
/// (index into field data role_names, in the order roles first appear).
PolyData landmarks_polydata(const std::vector<NamedPoint>& points, const std::string& frame);
/// The landmarks of a template, as they are (role "template") or moved ("fitted").
std::vector<NamedPoint> template_landmarks(const TorsoTemplate& t, const std::string& role);

}  // namespace torsomorph
