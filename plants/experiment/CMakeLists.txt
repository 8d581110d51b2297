# syntune::experiment — experiment files (JSON) to simulation objects (plants from a
# PlantRegistry, controllers, fuzzy µ schedules, scenarios), and a run's report: metrics
# table, metrics.json, trace.csv, plots. The embedded default experiment is
# experiments/robot2dof/fintsc.json, compiled in.
file(READ ${PROJECT_SOURCE_DIR}/experiments/robot2dof/fintsc.json SYNTUNE_DEFAULT_EXPERIMENT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/experiments/robot2dof/fintsc.json)
configure_file(src/default_experiment.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_experiment.cpp @ONLY)

syntune_add_library(syntune_experiment experiment
  SOURCES
    src/experiment.cpp
    src/fuzzy_loader.cpp
    src/run_report.cpp
    src/trace_csv.cpp
    src/trace_plot.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_experiment.cpp
  DEPENDS syntune::core syntune::io syntune::plants nlohmann_json::nlohmann_json)
