# Evaluation experiments. Other experiments add their sources to the list.
set(AFFORD_EVALUATION_SOURCES
  synthetic.cc  # synthetic evidence fusion, thesis §7.1 (include/afford/evaluation/synthetic.h)
  plot.cc       # SVG line plots of every experiment (include/afford/evaluation/plot.h)
)
afford_add_library(evaluation
  SOURCES ${AFFORD_EVALUATION_SOURCES}
  DEPS afford::selection afford::belief OpenMP::OpenMP_CXX)
# The synthetic fusion loops only vectorise when the compiler may assume that
# floating-point exceptions are not observed; this changes no computed value.
set_source_files_properties(synthetic.cc PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

afford_add_test(synthetic_test SOURCES synthetic_test.cc DEPS afford::evaluation)
afford_add_benchmark(synthetic_benchmark SOURCES synthetic_benchmark.cc DEPS afford::evaluation)

# The thesis's kitchen experiment (§7.2.1): simulation, perception, fusion and
# selection together (include/afford/evaluation/kitchen.h). Its own library so
# that the synthetic evaluation does not link the simulator.
afford_add_library(evaluation_kitchen SOURCES kitchen.cc
  DEPS afford::evaluation afford::sim_validate afford::perception afford::fusion afford::selection_scene)
afford_add_test(kitchen_test SOURCES kitchen_test.cc DEPS afford::evaluation_kitchen LABELS sim)
