add_executable(afford
  main.cc
  cli.cc
  cmd_evaluate.cc
  cmd_bench_hierarchy.cc
  cmd_detect.cc
  cmd_eval_segmentation.cc
  cmd_bench_perception.cc
  cmd_eval_synthetic.cc
  cmd_eval_kitchen.cc
  cmd_memory.cc
  cmd_validate_next.cc
  cmd_eval_table42.cc
  cmd_eval_ceilings.cc
  cmd_sim_capture.cc
  cmd_sim_validate.cc
  cmd_oac.cc
  cmd_run.cc
  cmd_pilot.cc
  cmd_bench_pilot.cc
)
target_link_libraries(afford PRIVATE afford::io afford::hierarchy afford::perception
                      afford::fusion afford::memory afford::selection afford::evaluation)
target_link_libraries(afford PRIVATE afford::sim afford::selection_scene afford::sim_validate)
target_link_libraries(afford PRIVATE afford::evaluation_kitchen afford::oac)
target_link_libraries(afford PRIVATE afford::strategy)
target_link_libraries(afford PRIVATE afford::pilot)
target_include_directories(afford PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

afford_add_test(afford_cli_test SOURCES afford_cli_test.cc DEPS afford::io afford::hierarchy)
if(TARGET afford_cli_test)
  add_dependencies(afford_cli_test afford)
  target_compile_definitions(afford_cli_test PRIVATE AFFORD_BIN="$<TARGET_FILE:afford>")
endif()

afford_add_test(sim_cli_test SOURCES sim_cli_test.cc DEPS nlohmann_json::nlohmann_json)
if(TARGET sim_cli_test)
  add_dependencies(sim_cli_test afford)
  target_compile_definitions(sim_cli_test PRIVATE AFFORD_BIN="$<TARGET_FILE:afford>")
endif()

# The PDDL export parsed and planned by a real planner (npm strips; skipped without node/npm).
add_test(NAME oac_pddl_planner_test COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-pddl $<TARGET_FILE:afford>)
set_tests_properties(oac_pddl_planner_test PROPERTIES SKIP_RETURN_CODE 77 LABELS oac TIMEOUT 300)
