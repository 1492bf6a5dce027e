# Evaluation experiments. Other experiments add their sources to the list.
set(AFFORD_EVALUATION_SOURCES
  synthetic.cc  # synthetic evidence fusion, thesis §7.1 (include/afford/evaluation/synthetic.h)
)
afford_add_library(evaluation
  SOURCES ${AFFORD_EVALUATION_SOURCES}
  DEPS afford::selection afford::belief OpenMP::OpenMP_CXX)
# The synthetic fusion loops only vectorise when the compiler may assume that
# floating-point exceptions are not observed; this changes no computed value.
set_source_files_properties(synthetic.cc PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

afford_add_test(synthetic_test SOURCES synthetic_test.cc DEPS afford::evaluation)
afford_add_benchmark(synthetic_benchmark SOURCES synthetic_benchmark.cc DEPS afford::evaluation)
