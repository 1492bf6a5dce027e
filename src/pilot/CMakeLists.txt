# The pilot interface (issue 11; docs/PILOT.md).
# Transport: HTTP and WebSocket on Boost.Beast/Asio (headers only, Debian's
# libboost-dev; DECISIONS 32), tokens, limits, roles, the worker that calls the
# Handler (handler.h); a WebSocket client for the tests and the load test
# (`afford bench pilot`). Service: what the afford.pilot/1 messages mean, over
# a strategy::PilotSession.
find_package(Boost 1.74 REQUIRED)

afford_add_library(pilot
  SOURCES
    http.cc
    server.cc
    client.cc
    load.cc
    service.cc
    encode.cc
  DEPS afford::core afford::strategy Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
# WebRoot()'s last resort: the bundle built into the build tree (web/ -> build/web).
target_compile_definitions(afford_pilot PRIVATE AFFORD_BUILD_WEB_DIR="${PROJECT_BINARY_DIR}/web")

afford_add_test(pilot_server_test SOURCES server_test.cc DEPS afford::pilot LABELS pilot)
afford_add_test(pilot_service_test SOURCES service_test.cc DEPS afford::pilot LABELS "pilot;sim")
