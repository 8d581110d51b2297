#include "syntune/distributed/mpi_runtime.hpp"

#include <mpi.h>

#include <stdexcept>
#include <string>

namespace syntune::distributed {

MpiRuntime::MpiRuntime() {
  int provided = MPI_THREAD_SINGLE;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("this MPI gives thread level " + std::to_string(provided) +
                             ", below MPI_THREAD_SERIALIZED, which syntune needs");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiRuntime::~MpiRuntime() {
  MPI_Finalize();
}

}  // namespace syntune::distributed
