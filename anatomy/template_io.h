#pragma once
/// @file
/// The template folder: template.json (bones, joints, landmarks, materials, parameters),
/// bones/<name>.vtp, tissue.vtu (cell data region) and template.pvd, in millimetres.

#include <filesystem>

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

/// The generator parameters as template.json records them (`parameters`).
nlohmann::json template_parameters_json(const TemplateParameters& p);

}  // namespace torsomorph
