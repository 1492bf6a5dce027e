# The persistent observation memory (SQLite, WAL; docs/MEMORY.md).
find_package(SQLite3 REQUIRED)
afford_add_library(memory SOURCES memory.cc scene_loader.cc next_validation.cc
  DEPS afford::fusion afford::io afford::selection afford::selection_scene SQLite::SQLite3 nlohmann_json::nlohmann_json)
afford_add_test(memory_test SOURCES memory_test.cc DEPS afford::memory)
afford_add_test(rebuild_test SOURCES rebuild_test.cc DEPS afford::memory)
afford_add_test(next_validation_test SOURCES next_validation_test.cc DEPS afford::memory)
afford_add_benchmark(memory_benchmark SOURCES memory_benchmark.cc DEPS afford::memory)
