# The template torso: the parametric generator (vertebrae, ribs, sternum, cartilage, pelvis,
# skin, tissue), rib shapes, template folders, drawings, and the literature values.
torsomorph_library(anatomy
  SOURCES rib_shape.cpp template_generator.cpp template_io.cpp template_reader.cpp template_svg.cpp torso_template.cpp
  PUBLIC_DEPS torsomorph::meshing torsomorph::multibody torsomorph::core)
