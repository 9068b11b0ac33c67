#pragma once
/// @file
/// Reading and writing meshes in VTK's formats (VTK behind this interface): STL, OBJ and
/// VTP surfaces in; VTP poly data, VTU tetrahedral meshes and PVD collections out.
/// Coordinates are written as given: torsomorph's outputs use millimetres.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/tet_mesh.h"
#include "meshing/triangle_mesh.h"
#include "meshing/voxelize.h"

namespace torsomorph {

/// A named data array: `values` is components x count (count = points or cells).
/// Integer fields are written as Int32, the others as Float64.
struct DataField {
  std::string name;
  Eigen::MatrixXd values;
  bool integer = false;

  int components() const { return static_cast<int>(values.rows()); }
  int count() const { return static_cast<int>(values.cols()); }
  static DataField scalar(std::string name, const Eigen::VectorXd& v, bool integer = false);
  static DataField vectors(std::string name, const Eigen::Matrix3Xd& v);
};

/// A named array of strings (names of bones, targets, regions), one per point or cell, or
/// any number as field data. Written as a vtkStringArray.
struct StringField {
  std::string name;
  std::vector<std::string> values;

  int count() const { return static_cast<int>(values.size()); }
};

/// Arrays of a whole data set (VTK field data): any number of values, no point or cell
/// association (name tables, units, the coordinate frame).
struct FieldData {
  std::vector<DataField> numbers;
  std::vector<StringField> strings;

  const StringField* string(const std::string& name) const;
  const DataField* number(const std::string& name) const;
};

/// Points with optional vertex, line and triangle cells (cells ordered vertices, lines,
/// triangles, as VTK orders them in a vtkPolyData).
struct PolyData {
  Eigen::Matrix3Xd points;
  bool vertex_cells = false;           ///< one vertex cell per point
  Eigen::Matrix2Xi lines;              ///< point index pairs
  Eigen::Matrix3Xi triangles;
  std::vector<DataField> point_data;
  std::vector<DataField> cell_data;
  std::vector<StringField> point_strings;
  std::vector<StringField> cell_strings;
  FieldData field_data;

  int num_cells() const;
  const DataField* point_field(const std::string& name) const;
  const DataField* cell_field(const std::string& name) const;
  const StringField* point_string(const std::string& name) const;
  const StringField* cell_string(const std::string& name) const;
};

/// A tetrahedral mesh with data, as written to and read from a VTU file.
struct TetGrid {
  Eigen::Matrix3Xd points;
  Eigen::Matrix4Xi tets;
  std::vector<DataField> point_data;
  std::vector<DataField> cell_data;
  std::vector<StringField> point_strings;
  std::vector<StringField> cell_strings;
  FieldData field_data;

  const DataField* point_field(const std::string& name) const;
  const DataField* cell_field(const std::string& name) const;
  const StringField* point_string(const std::string& name) const;
  const StringField* cell_string(const std::string& name) const;
};

/// Reads a closed or open triangle surface from .stl, .obj, .ply or .vtp (chosen by
/// extension); polygons are triangulated and duplicate points merged. Throws
/// std::invalid_argument naming the file for a missing, unreadable or empty file or an
/// unknown extension.
TriangleMesh read_surface(const std::filesystem::path& file);

/// Writes a triangle surface as .stl (binary; single-precision coordinates, as the format
/// holds them), .obj, .ply (binary) or .vtp, chosen by extension; FileError when it cannot be
/// written, std::invalid_argument for another extension.
void write_surface(const std::filesystem::path& file, const TriangleMesh& mesh);

/// Writes a label volume as NIfTI-1 (`.nii`, or gzip-compressed `.nii.gz`), unsigned 8-bit
/// voxels, with `voxel_to_world` (voxel indices i, j, k to world millimetres; a rotation and
/// the spacing) as its qform and sform. FileError when it cannot be written.
void write_nifti_labels(const std::filesystem::path& file, const LabelVolume& volume, const Eigen::Matrix4d& voxel_to_world);

/// A NIfTI label volume as read: the labels on the voxel grid (origin 0, spacing 1: indices)
/// and the voxel-to-world matrix (the sform when it has one, else the qform) [mm].
struct NiftiLabels {
  LabelVolume volume;
  Eigen::Matrix4d voxel_to_world = Eigen::Matrix4d::Identity();
};
/// Reads a NIfTI label volume of integer voxels (labels 0..255); std::invalid_argument naming
/// the file for a missing or unreadable file, floating-point voxels or labels out of range.
NiftiLabels read_nifti_labels(const std::filesystem::path& file);

/// The surface formats read_surface and write_surface know: ".stl", ".obj", ".ply", ".vtp".
const std::vector<std::string>& surface_extensions();

void write_vtp(const std::filesystem::path& file, const PolyData& data);
PolyData read_vtp(const std::filesystem::path& file);
/// The surface as a VTP with optional data.
void write_surface_vtp(const std::filesystem::path& file, const TriangleMesh& mesh,
                       const std::vector<DataField>& point_data = {}, const std::vector<DataField>& cell_data = {});

void write_vtu(const std::filesystem::path& file, const TetGrid& grid);
TetGrid read_vtu(const std::filesystem::path& file);

/// One data set of a ParaView collection: a file (relative to the .pvd), its time step
/// and part index (parts of one time step are shown together), and a name.
struct PvdEntry {
  std::string file;
  double timestep = 0.0;
  int part = 0;
  std::string name;
};
/// Writes a ParaView Data (.pvd) collection; plain XML, no VTK needed.
void write_pvd(const std::filesystem::path& file, const std::vector<PvdEntry>& entries);

/// The version of VTK this program was built with ("9.1.0").
std::string vtk_version();

}  // namespace torsomorph
