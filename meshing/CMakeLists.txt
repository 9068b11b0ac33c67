torsomorph_library(meshing
  SOURCES alpha_wrap.cpp primitives.cpp rib_shape.cpp surface_checks.cpp sweep.cpp template_generator.cpp
          tetrahedralize.cpp torso_template.cpp triangle_mesh.cpp vtk_data.cpp vtk_io.cpp
  PUBLIC_DEPS torsomorph::core
  PRIVATE_DEPS torsomorph_tetgen CGAL::CGAL ${VTK_LIBRARIES})
