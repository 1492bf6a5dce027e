# Perception stage (S1-S3): clouds -> segments -> primitives.
#
# Debian 12: VTK 9.1's package config (pulled in by PCL) refers to an MPI::MPI_C
# target that it never defines, which breaks CMake's generate step. An empty
# imported target satisfies it; we also ask only for the PCL components we use.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
set(AFFORD_PCL_COMPONENTS common io filters features search kdtree octree
    sample_consensus segmentation registration surface)
set(AFFORD_PCL_COMPONENTS "${AFFORD_PCL_COMPONENTS}" PARENT_SCOPE)  # for affordConfig.cmake
find_package(PCL 1.10 REQUIRED COMPONENTS ${AFFORD_PCL_COMPONENTS})
# nanoflann (headers only) for the k-NN graph of unorganized clouds
# (DECISIONS 39); private, so no installed consumer needs it.
find_package(nanoflann 1.4 REQUIRED)
get_target_property(AFFORD_NANOFLANN_INCLUDE nanoflann::nanoflann INTERFACE_INCLUDE_DIRECTORIES)

afford_add_library(perception
  SOURCES
    cloud_io.cc
    cloud_header.cc
    options.cc  # option validation, method names, preset defaults (no PCL)
    preprocess.cc
    registration.cc
    labelled.cc  # segments from given point labels (include/afford/perception/labelled.h)
    organized.cc
    graph.cc  # the k-NN graph and the "graph" segmentation of unorganized clouds
    segmentation.cc
    primitives.cc
    pipeline.cc
    metrics.cc
    preset.cc
    visibility.cc
  DEPS afford::geometry afford::core Eigen3::Eigen nlohmann_json::nlohmann_json
       OpenMP::OpenMP_CXX)
# PCL stays private: no PCL type appears in afford/perception/*.h.
target_include_directories(afford_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${AFFORD_NANOFLANN_INCLUDE})
target_compile_definitions(afford_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(afford_perception PRIVATE ${PCL_LIBRARIES})
# Eigen's alignment and allocator are capped project-wide (top-level
# CMakeLists.txt) to match Debian's PCL. This library, the one that hands
# PCL types back and forth, is also compiled for the baseline ISA PCL was
# built for, so no PCL template instantiated here differs from PCL's own.
target_compile_options(afford_perception PRIVATE -march=x86-64 -mtune=native)

afford_add_test(perception_cloud_io_test SOURCES cloud_io_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_pipeline_test SOURCES pipeline_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_labelled_test SOURCES labelled_test.cc DEPS afford::perception)
afford_add_test(perception_metrics_test SOURCES metrics_test.cc DEPS afford::perception
                LABELS perception)
afford_add_test(perception_real_data_test SOURCES real_data_test.cc
                DEPS afford::perception afford::hierarchy afford::io LABELS perception)
afford_add_benchmark(perception_benchmark SOURCES perception_benchmark.cc DEPS afford::perception)
afford_add_test(perception_cloud_robustness_test SOURCES cloud_robustness_test.cc
                DEPS afford::perception LABELS perception)
