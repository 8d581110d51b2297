# syntune::tuner — parameter spaces over experiment files, costs, the evaluator interface
# and the optimiser drivers (NLopt global and local searches, Ceres least squares), run
# in parallel on TBB. The tuner never includes CLI code.
find_package(NLopt 2.7 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(TBB 2021 REQUIRED)

# The embedded default job: experiments/robot2dof/tune_fintsc.json, compiled in.
file(READ ${PROJECT_SOURCE_DIR}/experiments/robot2dof/tune_fintsc.json SYNTUNE_DEFAULT_TUNING)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/experiments/robot2dof/tune_fintsc.json)
configure_file(src/default_tuning.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_tuning.cpp @ONLY)

syntune_add_library(syntune_tuner tuner
  SOURCES
    # the evaluator interface and the optimisers
    src/objective.cpp
    src/local_backend.cpp
    src/nlopt_search.cpp
    src/least_squares_polish.cpp
    src/portfolio.cpp
    # tuning problems over experiment files
    src/cost.cpp
    src/document_path.cpp
    src/experiment_objective.cpp
    src/gains_file.cpp
    src/parameter_space.cpp
    src/tuning_job.cpp
    src/tuning_spec.cpp
    src/comparison.cpp
    src/reproduction.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_tuning.cpp
  DEPENDS syntune::experiment NLopt::nlopt Ceres::ceres TBB::tbb)
