torsomorph_library(meshing
  SOURCES triangle_mesh.cpp
  PUBLIC_DEPS torsomorph::core)
