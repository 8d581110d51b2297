#pragma once
// MpiRuntime: MPI for the life of one object (MPI_Init_thread, then MPI_Finalize when it
// ends). syntune asks for MPI_THREAD_SERIALIZED: on rank 0 one thread, the MpiBackend's
// dispatcher, makes every MPI call while the searches run; before and after it, the
// calling thread (the problem's broadcast, the workers' shutdown).
//
//   MpiRuntime mpi;                // under mpirun -np N: rank 0 .. N-1
//   if (mpi.rank() != 0) return serve_tuning_problem(mpi);
namespace syntune::distributed {

class MpiRuntime {
 public:
  /// @throws std::runtime_error if MPI cannot start or gives less than SERIALIZED threads.
  MpiRuntime();
  ~MpiRuntime();
  MpiRuntime(const MpiRuntime&) = delete;
  MpiRuntime& operator=(const MpiRuntime&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace syntune::distributed
