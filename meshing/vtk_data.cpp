// The VTK-free part of vtk_io.h: data containers that code without VTK can build and read.

#include "meshing/vtk_io.h"

namespace torsomorph {

namespace {

template <class Field>
const Field* find(const std::vector<Field>& fields, const std::string& name) {
  for (const Field& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

DataField DataField::scalar(std::string name, const Eigen::VectorXd& v, bool integer) {
  return {std::move(name), v.transpose(), integer};
}

DataField DataField::vectors(std::string name, const Eigen::Matrix3Xd& v) { return {std::move(name), v, false}; }

int PolyData::num_cells() const {
  return (vertex_cells ? static_cast<int>(points.cols()) : 0) + static_cast<int>(lines.cols()) +
         static_cast<int>(triangles.cols());
}

const DataField* PolyData::point_field(const std::string& name) const { return find(point_data, name); }
const DataField* PolyData::cell_field(const std::string& name) const { return find(cell_data, name); }
const DataField* TetGrid::point_field(const std::string& name) const { return find(point_data, name); }
const DataField* TetGrid::cell_field(const std::string& name) const { return find(cell_data, name); }
const StringField* PolyData::point_string(const std::string& name) const { return find(point_strings, name); }
const StringField* PolyData::cell_string(const std::string& name) const { return find(cell_strings, name); }
const StringField* TetGrid::point_string(const std::string& name) const { return find(point_strings, name); }
const StringField* TetGrid::cell_string(const std::string& name) const { return find(cell_strings, name); }
const StringField* FieldData::string(const std::string& name) const { return find(strings, name); }
const DataField* FieldData::number(const std::string& name) const { return find(numbers, name); }

}  // namespace torsomorph
