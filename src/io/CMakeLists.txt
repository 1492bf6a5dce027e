afford_add_library(io SOURCES primitives_json.cc affordances_json.cc ply.cc
  DEPS afford::hierarchy nlohmann_json::nlohmann_json)
afford_add_test(io_test SOURCES io_test.cc DEPS afford::io)
