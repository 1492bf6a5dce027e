afford_add_library(hierarchy SOURCES embodiment.cc hierarchy.cc engine.cc scene.cc composition.cc
  DEPS afford::sampling afford::belief nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
afford_add_test(hierarchy_test SOURCES hierarchy_test.cc DEPS afford::hierarchy)
afford_add_test(engine_test SOURCES engine_test.cc DEPS afford::hierarchy)
afford_add_benchmark(hierarchy_benchmark SOURCES hierarchy_benchmark.cc DEPS afford::hierarchy)
