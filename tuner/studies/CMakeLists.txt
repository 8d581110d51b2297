# syntune::studies — studies on top of tuning: `compare` (variants tuned alike over seeds,
# judged on held-out scenarios) and `reproduce` (the paper's tables and claims), with their
# report models and the HTML/Markdown/CSV writers.
syntune_add_library(syntune_studies studies
  SOURCES
    src/comparison.cpp
    src/comparison_report.cpp
    src/report_format.cpp
    src/pareto_comparison.cpp
    src/weight_sweep.cpp
    src/reproduction.cpp
    src/reproduction_claims.cpp
    src/reproduction_file.cpp
    src/reproduction_report.cpp
  DEPENDS syntune::tuner)
