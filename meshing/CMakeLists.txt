torsomorph_library(meshing
  SOURCES primitives.cpp surface_checks.cpp tetrahedralize.cpp triangle_mesh.cpp vtk_io.cpp
  PUBLIC_DEPS torsomorph::core
  PRIVATE_DEPS torsomorph_tetgen CGAL::CGAL ${VTK_LIBRARIES})
