# syntune::core — what every plant and controller shares: signals, the plant and
# controller interfaces, the control laws, integrators, the simulator and metrics.
syntune_add_library(syntune_core core
  SOURCES
    src/controllers.cpp
    src/design_checks.cpp
    src/disturbance.cpp
    src/fintsc_nth.cpp
    src/fuzzy_mu.cpp
    src/errors.cpp
    src/fuzzy/fuzzy_system.cpp
    src/fuzzy/membership.cpp
    src/fuzzy/reducers.cpp
    src/fuzzy/type_reducer.cpp
    src/line_envelope.cpp
    src/metrics.cpp
    src/parameters.cpp
    src/plant.cpp
    src/reference.cpp
    src/simulator.cpp
    src/trace.cpp
    src/validation.cpp
  DEPENDS Eigen3::Eigen)

# syntune::io — generic file input and output: strict JSON reading with one document-path
# convention, atomic files and their fingerprints, folder locks, CSV, gnuplot without a
# shell, HTML/Markdown tables.
add_subdirectory(io)
