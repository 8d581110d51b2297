# The tuner layer, three libraries (one folder each):
#   optimisers/  syntune::optimisers  the evaluator interface (Objective, EvaluationBackend)
#                                     and the optimisers: NLopt searches, the Ceres
#                                     least-squares polish, the TBB portfolio. Needs only
#                                     NLopt, Ceres and TBB: it knows nothing of controllers.
#   tuning/      syntune::tuner       tuning over experiments: parameter spaces, costs, the
#                                     closed-loop objective, tuning files, the tuning job,
#                                     checkpoints, gains files, the tuning plots.
#   studies/     syntune::studies     studies built on tuning: `compare` and `reproduce`,
#                                     with their report models and writers.
#   distributed/ syntune::distributed tuning on MPI ranks (-DSYNTUNE_MPI=ON): the MPI
#                                     backend and the problem every rank rebuilds.
# The tuner never includes CLI code (experiments/).
find_package(NLopt 2.7 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(TBB 2021 REQUIRED)
find_package(Pagmo 2.18 REQUIRED)

add_subdirectory(optimisers)
add_subdirectory(tuning)
add_subdirectory(studies)
if(SYNTUNE_MPI)
  add_subdirectory(distributed)
endif()
