# Next-observation selection (thesis eq. 7.7 / Algorithm 3, and our strategies).
afford_add_library(selection SOURCES next_observation.cc DEPS afford::core)
afford_add_test(next_observation_test SOURCES next_observation_test.cc DEPS afford::selection)
# Candidates over a fused scene (validate-next, the simulated validation loop).
afford_add_library(selection_scene SOURCES pose_candidates.cc DEPS afford::selection afford::fusion)
