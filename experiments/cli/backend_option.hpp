#pragma once
// --backend local|mpi: where a command's tuning jobs evaluate (tune, compare,
// reproduce --retune). With mpi, under mpirun, rank 0 runs the command and the other ranks
// serve its jobs' evaluations (syntune/distributed/mpi_tuning.hpp).
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "syntune/tuner/tuning_job.hpp"

namespace syntune::cli {

void add_backend_option(CLI::App& command, std::string& backend);

/// What a command runs with its jobs' evaluator factory (empty: this machine) and the
/// threads its jobs need at least.
using CommandBody = std::function<int(const tuner::EvaluatorFactory&, int min_threads)>;

/// local: body({}, 0). mpi: body on rank 0 with the MPI session's factory, the other ranks
/// serve; @throws InputError if this syntune has no MPI.
int run_with_backend(const std::string& backend, const CommandBody& body);

}  // namespace syntune::cli
