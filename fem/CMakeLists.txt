torsomorph_library(fem
  SOURCES box_grid.cpp material.cpp stable_neo_hookean.cpp tet_elasticity.cpp tet_geometry.cpp
  PUBLIC_DEPS torsomorph::core)
