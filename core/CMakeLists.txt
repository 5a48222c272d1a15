# kpmp::core: value types, scene and run loading, the robot model, the physics interface.
# No engine, OMPL or Prolog header may be included here.
kpmp_add_library(kpmp_core kpmp::core
  SOURCES
    types.cpp
    error.cpp
    robot_model.cpp
    scene.cpp
    scene_loader.cpp
    run_config.cpp
    run_parameters.cpp
    yaml_util.cpp
    decimal.cpp
    yaml_document.cpp
    world_state.cpp
    body_table.cpp
    robot_collision.cpp
    engine_registry.cpp
    output_file.cpp
    input_file.cpp
  PUBLIC_LIBS
    Eigen3::Eigen
  PRIVATE_LIBS
    yaml-cpp
    PkgConfig::URDFDOM
)
