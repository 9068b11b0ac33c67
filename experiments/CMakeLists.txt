torsomorph_library(experiments
  SOURCES bench.cpp case_file.cpp curves.cpp demo.cpp fit.cpp fit_params.cpp input_file.cpp json_reader.cpp metric_names.cpp metrics.cpp model_output.cpp targets.cpp
          synthetic_case.cpp template_scaling.cpp output_dir.cpp random_system.cpp soft_block.cpp solver_json.cpp
          spine_chain.cpp svg.cpp template_io.cpp template_reader.cpp template_svg.cpp torso_model.cpp
  PUBLIC_DEPS torsomorph::coupling torsomorph::meshing nlohmann_json::nlohmann_json)

add_executable(torsomorph main.cpp)
target_link_libraries(torsomorph PRIVATE torsomorph::experiments CLI11::CLI11 torsomorph_warnings)
set_target_properties(torsomorph PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
