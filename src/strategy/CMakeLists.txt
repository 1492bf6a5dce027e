# The autonomous strategies of `afford run` (thesis §7.3; SPEC §12;
# docs/STRATEGIES.md): perception into the memory, base placement, the
# scenarios, pilot scripts and the afford.run/1 reports.
afford_add_library(strategy
  SOURCES
    perceive.cc
    report.cc
    strategy.cc
    scenarios.cc
    clear_path.cc
    pilot.cc
  DEPS afford::oac afford::sim_validate afford::perception afford::fusion afford::memory
       nlohmann_json::nlohmann_json)
afford_add_test(strategy_test SOURCES strategy_test.cc DEPS afford::strategy LABELS sim)
