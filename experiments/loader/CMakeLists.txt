# syntune::experiment — experiment files (JSON) to simulation objects, and reports.
# The embedded default experiment is experiments/robot2dof/fintsc.json, compiled in.
file(READ ${PROJECT_SOURCE_DIR}/experiments/robot2dof/fintsc.json SYNTUNE_DEFAULT_EXPERIMENT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/experiments/robot2dof/fintsc.json)
configure_file(src/default_experiment.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_experiment.cpp @ONLY)

syntune_add_library(syntune_experiment experiment
  SOURCES
    src/experiment.cpp
    src/folder_lock.cpp
    src/fuzzy_loader.cpp
    src/json_reader.cpp
    src/report.cpp
    src/tuning_plots.cpp
    src/html_report.cpp
    src/reproduction_report.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_experiment.cpp
  DEPENDS syntune::core syntune::plants nlohmann_json::nlohmann_json)
