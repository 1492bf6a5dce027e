# Evidence fusion: observations and the fused belief of a scene (SPEC §7, §8).
afford_add_library(fusion SOURCES observation.cc fused_scene.cc free_space.cc
  DEPS afford::hierarchy afford::sampling afford::belief)
afford_add_test(fusion_test SOURCES fusion_test.cc DEPS afford::fusion)
afford_add_test(fusion_free_space_test SOURCES free_space_test.cc DEPS afford::fusion)
afford_add_benchmark(fusion_benchmark SOURCES fusion_benchmark.cc DEPS afford::fusion)
