# syntune::optimisers — the evaluator interface and the optimiser drivers (NLopt global
# and local searches, Ceres least squares), run in parallel on TBB; pagmo2's NSGA-II for
# multi-objective jobs (Pareto fronts, hypervolumes).
syntune_add_library(syntune_optimisers optimisers
  SOURCES
    src/objective.cpp
    src/parted_objective.cpp
    src/local_backend.cpp
    src/nlopt_search.cpp
    src/cmaes_search.cpp
    src/polish_options.cpp
    src/least_squares_polish.cpp
    src/gradient_polish.cpp
    src/exact_evaluation_cache.cpp
    src/portfolio.cpp
    src/stop_reason.cpp
    src/pareto_front.cpp
    src/nsga2_search.cpp
    src/vector_through_residuals.cpp
  DEPENDS NLopt::nlopt Ceres::ceres TBB::tbb Pagmo::pagmo)
