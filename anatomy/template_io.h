#pragma once
/// @file
/// The template folder: template.json (bones, joints, landmarks, materials, parameters),
/// bones/<name>.vtp, tissue.vtu (cell data region) and template.pvd, in millimetres.

#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "core/output_dir.h"
#include "anatomy/torso_template.h"
#include "meshing/vtk_io.h"

namespace torsomorph {

/// Writes the folder atomically (a temporary sibling renamed at the end), with frontal.svg
/// and sagittal.svg drawings.
/// Result folders of `torsomorph template` (command "template") are replaced, nothing else.
void write_template(const TorsoTemplate& tpl, const std::filesystem::path& dir);
/// Writes the files into `out` without committing it.
void write_template(const TorsoTemplate& tpl, OutputDir& out);

/// Where the mesh files a template.json names come from: the template folder (read_template)
/// or meshes held in memory (tests, the fuzzer). Paths are relative to the folder.
class TemplateFiles {
 public:
  virtual ~TemplateFiles() = default;
  /// The file's name for messages.
  virtual std::string name(const std::string& rel) const = 0;
  /// Why the file cannot be read ("no such file", "is not a regular file"), or "".
  virtual std::string problem(const std::string& rel) const = 0;
  /// The surface or tissue mesh; std::invalid_argument for a file that cannot be parsed.
  virtual TriangleMesh surface(const std::string& rel) const = 0;
  virtual TetGrid tissue(const std::string& rel) const = 0;
};

/// Parses and validates a template.json text (named `json_name` in messages) with its mesh
/// files from `files`: the checks of read_template.
TorsoTemplate template_from_json(const std::string& text, const std::string& json_name, const TemplateFiles& files);

/// Reads a template folder written by write_template or by hand. Throws InputError naming
/// the file and the JSON path for a broken mesh, a joint naming an unknown bone, a
/// missing landmark of docs/metrics.md, or any malformed entry.
TorsoTemplate read_template(const std::filesystem::path& dir);

/// The TotalSegmentator class name of a bone (its published class map): vertebrae_T1 ..
/// vertebrae_L5, rib_left_1 .. rib_right_12 (rib_L6 is the patient's left sixth rib),
/// sternum; the template's one-piece pelvis is "pelvis" (the class map splits it into sacrum,
/// hip_left and hip_right).
std::string segmentation_class(const TemplateBone& bone);

/// The template as surfaces, one file per bone named by its segmentation_class, the costal
/// cartilage regions together as costal_cartilages and the skin as skin, each with extension
/// `ext` (surface_extensions(): .stl, .obj, .ply, .vtp), in the template's frame [mm], and
/// classes.csv (file, class, bone, kind) naming what each file holds.
void write_template_meshes(const TorsoTemplate& tpl, OutputDir& out, const std::string& ext);

/// The label of a TotalSegmentator class in its "total" task's class map (version 2;
/// Wasserthal et al. 2023, Radiol Artif Intell 5:e230024; `class_map["total"]` of the
/// package's totalsegmentator/map_to_binary.py):
/// vertebrae_L5 27 .. vertebrae_T1 43, rib_left_N 91 + N, rib_right_N 103 + N, sternum 116,
/// costal_cartilages 117, sacrum 25, hip_left 77, hip_right 78; 0 for another name.
int segmentation_label(const std::string& segmentation_class);

/// The template as a label volume of `spacing_mm` voxels in TotalSegmentator's labels, in
/// NIfTI's RAS world (x the patient's right, y anterior, z superior; mm): every bone, and the
/// costal cartilage (where no bone is). The one-piece pelvis is split as the class map splits
/// it: its voxels within the sacrum's half-width of the midline (1.05 times L5's half-width
/// plus 10 mm, adult, as the built-in generator shapes the sacrum's alae) are sacrum, the
/// others hip_left or hip_right by side. Written atomically; an existing file only with
/// `overwrite`. Returns the labels written, with their voxel counts.
std::map<int, size_t> write_template_segmentation(const TorsoTemplate& tpl, const std::filesystem::path& file, double spacing_mm,
                                                  bool overwrite, const std::string& option = "--write-segmentation");

/// Whether `file` names a NIfTI file (.nii or .nii.gz); write_template_segmentation refuses others.
bool is_nifti_name(const std::filesystem::path& file);

/// The matrix from the template's frame (x the patient's left, y superior, z anterior) to
/// NIfTI's RAS world, both in mm.
Eigen::Matrix4d template_to_ras();

/// The generator parameters as template.json records them (`parameters`).
nlohmann::json template_parameters_json(const TemplateParameters& p);

}  // namespace torsomorph
