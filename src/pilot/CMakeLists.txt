# The pilot interface (issue 11; docs/PILOT.md): the service that gives the
# afford.pilot/1 messages their meaning over a strategy::PilotSession.
afford_add_library(pilot
  SOURCES
    service.cc
    encode.cc
  DEPS afford::strategy nlohmann_json::nlohmann_json)
afford_add_test(service_test SOURCES service_test.cc DEPS afford::pilot LABELS sim)
