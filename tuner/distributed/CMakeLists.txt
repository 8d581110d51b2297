# syntune::distributed — tuning on the ranks of an MPI job (Open MPI, built with
# -DSYNTUNE_MPI=ON): MpiRuntime, the MpiBackend (an EvaluationBackend whose evaluations run
# on the other ranks) and the problem every rank rebuilds from rank 0's document.
syntune_add_library(syntune_distributed distributed
  SOURCES
    src/mpi_runtime.cpp
    src/mpi_objective.cpp
    src/mpi_tuning.cpp
  DEPENDS syntune::tuner MPI::MPI_CXX)
