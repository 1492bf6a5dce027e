afford_add_library(sampling SOURCES sampling.cc extents.cc table42.cc DEPS afford::geometry)
afford_add_test(sampling_test SOURCES sampling_test.cc DEPS afford::sampling)
