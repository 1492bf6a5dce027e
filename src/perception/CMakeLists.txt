# Perception stage (S1-S3): clouds -> segments -> primitives.
#
# Debian 12: VTK 9.1's package config (pulled in by PCL) refers to an MPI::MPI_C
# target that it never defines, which breaks CMake's generate step. An empty
# imported target satisfies it; we also ask only for the PCL components we use.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters features search kdtree octree
             sample_consensus segmentation registration surface)

afford_add_library(perception
  SOURCES
    cloud_io.cc
    preprocess.cc
    registration.cc
    organized.cc
    segmentation.cc
    primitives.cc
    pipeline.cc
    metrics.cc
    preset.cc
  DEPS afford::geometry afford::core Eigen3::Eigen nlohmann_json::nlohmann_json
       OpenMP::OpenMP_CXX)
# PCL stays private: no PCL type appears in afford/perception/*.h.
target_include_directories(afford_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(afford_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(afford_perception PRIVATE ${PCL_LIBRARIES})
# PCL is built without -march=native. With AVX, Eigen would use its own
# aligned malloc in our code while PCL's compiled code frees with std::free
# (and vice versa) — a crash. Cap Eigen's alignment at 16 bytes (what PCL was
# built with) in this library; its public structs hold no aligned Eigen type.
target_compile_definitions(afford_perception PRIVATE EIGEN_MAX_ALIGN_BYTES=16)
# And the library is compiled for the baseline ISA PCL itself was built for:
# with -march=native (AVX-512) a pcl::PointCloud filled by PCL and released by
# our code aborts with "double free or corruption" (measured, also with the
# alignment cap). The flag comes after the project's -march=native and wins.
target_compile_options(afford_perception PRIVATE -march=x86-64 -mtune=native)

afford_add_test(perception_cloud_io_test SOURCES cloud_io_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_pipeline_test SOURCES pipeline_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_metrics_test SOURCES metrics_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_real_data_test SOURCES real_data_test.cc
                DEPS afford::perception afford::hierarchy afford::io LABELS perception)
afford_add_benchmark(perception_benchmark SOURCES perception_benchmark.cc DEPS afford::perception)
