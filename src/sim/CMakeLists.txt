# Simulation stage: MJCF worlds through MuJoCo, the simulated depth camera,
# the hands, reachability and the validation actions (SPEC §11).
find_package(mujoco 2.2 REQUIRED)

afford_add_library(sim
  SOURCES
    world.cc
    raycast.cc
    camera.cc
    capture.cc
  DEPS afford::core afford::perception Eigen3::Eigen mujoco::mujoco nlohmann_json::nlohmann_json
       OpenMP::OpenMP_CXX)

afford_add_test(sim_world_test SOURCES world_test.cc DEPS afford::sim LABELS sim)
afford_add_test(sim_camera_test SOURCES camera_test.cc DEPS afford::sim LABELS sim)
afford_add_benchmark(sim_camera_benchmark SOURCES camera_benchmark.cc DEPS afford::sim)
afford_add_test(sim_worlds_test SOURCES worlds_test.cc DEPS afford::sim LABELS sim)
afford_add_test(sim_perception_test SOURCES perception_test.cc DEPS afford::sim afford::hierarchy LABELS sim)

# The hands, reachability, the validation actions and the programs of OACs
# (docs/ACTIONS.md).
afford_add_library(sim_actions
  SOURCES
    hands.cc
    reach.cc
    motion.cc
    actions.cc
    program.cc
  DEPS afford::sim afford::hierarchy afford::geometry nlohmann_json::nlohmann_json)
afford_add_test(sim_actions_test SOURCES actions_test.cc DEPS afford::sim_actions LABELS sim)
afford_add_test(sim_reach_test SOURCES reach_test.cc DEPS afford::sim_actions LABELS sim)
afford_add_test(sim_program_test SOURCES program_test.cc DEPS afford::sim_actions LABELS sim)

# Validation in simulation into the memory (afford sim validate).
afford_add_library(sim_validate SOURCES validate.cc
  DEPS afford::sim_actions afford::memory afford::selection_scene nlohmann_json::nlohmann_json)
afford_add_test(sim_validate_test SOURCES validate_test.cc DEPS afford::sim_validate LABELS sim)
afford_add_benchmark(sim_actions_benchmark SOURCES actions_benchmark.cc DEPS afford::sim_actions)
afford_add_benchmark(sim_program_benchmark SOURCES program_benchmark.cc DEPS afford::sim_actions)
