# syntune::tuner — tuning problems over experiments: parameter spaces (paths into the
# resolved experiment), costs, the closed-loop objective, tuning files, the tuning job with
# its checkpoint, gains file and plots.

# The embedded default job: experiments/robot2dof/tune_fintsc.json, compiled in.
file(READ ${PROJECT_SOURCE_DIR}/experiments/robot2dof/tune_fintsc.json SYNTUNE_DEFAULT_TUNING)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/experiments/robot2dof/tune_fintsc.json)
configure_file(src/default_tuning.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_tuning.cpp @ONLY)

syntune_add_library(syntune_tuner tuner
  SOURCES
    src/cost.cpp
    src/cost_scaling.cpp
    src/document_path.cpp
    src/experiment_objective.cpp
    src/gains_file.cpp
    src/monte_carlo.cpp
    src/objective_spec.cpp
    src/pareto_checkpoint.cpp
    src/pareto_job.cpp
    src/pareto_objective.cpp
    src/pareto_plot.cpp
    src/pareto_summary.cpp
    src/parameter_space.cpp
    src/requirement.cpp
    src/sensitivity.cpp
    src/checkpoint.cpp
    src/trial_log.cpp
    src/tuning_job.cpp
    src/tuning_summary.cpp
    src/tuning_plots.cpp
    src/tuning_spec.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_tuning.cpp
  DEPENDS syntune::optimisers syntune::experiment syntune::io)
