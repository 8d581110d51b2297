# syntune::plants — plant models and the registry that names them.
syntune_add_library(syntune_plants plants
  SOURCES
    src/expression_plant.cpp
    src/integrator_chain.cpp
    src/pendulum.cpp
    src/plant_registry.cpp
    src/servo_hydraulic.cpp
    src/robot2dof.cpp
  DEPENDS syntune::core muparser::muparser)

# syntune::experiment — experiment files (JSON) to plants, controllers and scenarios, and
# what a run leaves behind (metrics, traces, plots).
add_subdirectory(experiment)
