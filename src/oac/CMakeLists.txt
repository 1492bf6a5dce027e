# OACs: the library as data (data/oacs, afford.oac/1), proposals from the
# fused belief, execution in the simulated world, PDDL export (SPEC §12,
# docs/OAC.md).
afford_add_library(oac
  SOURCES
    oac.cc
    proposals.cc
    execute.cc
    pddl.cc
  DEPS afford::sim_validate afford::memory afford::hierarchy nlohmann_json::nlohmann_json)
afford_add_test(oac_test SOURCES oac_test.cc DEPS afford::oac LABELS oac)
afford_add_test(oac_execute_test SOURCES execute_test.cc DEPS afford::oac LABELS oac sim)
