afford_add_library(belief SOURCES belief.cc DEPS afford::core)
afford_add_test(belief_test SOURCES belief_test.cc DEPS afford::belief)
afford_add_benchmark(belief_benchmark SOURCES belief_benchmark.cc DEPS afford::belief)
