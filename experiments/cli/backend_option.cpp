#include "backend_option.hpp"

#include <csignal>
#include <iomanip>
#include <iostream>

#include "syntune/core/errors.hpp"
#ifdef SYNTUNE_WITH_MPI
#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/distributed/mpi_tuning.hpp"
#endif

namespace syntune::cli {

void add_backend_option(CLI::App& command, std::string& backend) {
  command
      .add_option("--backend", backend,
                  "where evaluations run: local (this machine's threads) or mpi (the other "
                  "ranks of mpirun -np N; rank 0 runs the searches)")
      ->check(CLI::IsMember({"local", "mpi"}));
}

int run_with_backend(const std::string& backend, const CommandBody& body) {
  if (backend != "mpi") return body({}, 0);
#ifdef SYNTUNE_WITH_MPI
  distributed::MpiRuntime mpi;
  if (mpi.rank() != 0) {
    // Ctrl-C reaches every rank (mpirun forwards it): a worker keeps serving until rank 0,
    // which stops its searches and writes the best so far, ends the session
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, SIG_IGN);
    std::signal(SIGUSR1, SIG_IGN);
    return distributed::serve_tuning_problems(mpi);
  }
  distributed::MpiTuningSession session(mpi);  // its end releases the workers, however
  std::cerr << "syntune: MPI: rank 0 runs the searches, " << session.workers()
            << " worker rank(s) the simulations\n";
  const int status = body(session.evaluators(), session.workers());
  std::cerr << "syntune: MPI: " << session.dispatched() << " work items on the workers, busy "
            << std::fixed << std::setprecision(0) << 100.0 * session.utilisation()
            << " % of their time\n";
  return status;
#else
  (void)body;
  throw InputError(
      "--backend mpi: this syntune was built without MPI (configure with -DSYNTUNE_MPI=ON; "
      "Debian: libopenmpi-dev openmpi-bin)");
#endif
}

}  // namespace syntune::cli
