cmake_minimum_required(VERSION 3.25)
project(afford VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(AFFORD_NATIVE "Optimise for the building machine's CPU (-march=native)" ON)
option(AFFORD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AFFORD_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(AFFORD_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
option(AFFORD_BUILD_PYTHON "Build the Python module (python/; pybind11 and NumPy from Debian)" ON)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
  if(AFFORD_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
# Eigen's heap allocator must match Debian's PCL build in every translation
# unit: PCL calls Eigen::internal::aligned_malloc (an inline function that the
# dynamic linker may bind to our executable's copy) and frees with std::free.
# With -march=native (AVX, 32/64-byte alignment) or under ASan (which turns off
# Eigen's "malloc is already aligned" path) our copy is Eigen's hand-made
# allocator and PCL's free aborts ("double free or corruption"). 16-byte
# alignment is what glibc's (and ASan's) malloc guarantees on x86-64.
# The definitions are afford::core's PUBLIC compile definitions
# (src/core/CMakeLists.txt), so they reach every target linking afford,
# here and in projects using the installed package.
# The Python module is a shared object that links the static libraries, so
# they are compiled position-independent; without semantic interposition the
# compiler optimises them as it does for the executables (docs/PYTHON.md).
if(AFFORD_BUILD_PYTHON AND NOT AFFORD_SANITIZE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
if(AFFORD_SANITIZE)
  add_compile_options(-fsanitize=${AFFORD_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${AFFORD_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)

# Shipped data (robots, hierarchy, presets, scenes) is found at run time by
# afford::DataDir() (include/afford/core/data_dir.h). Tests find the real-sensor
# datasets in $AFFORD_DATASETS, by default ../shared/data beside the checkout;
# those that need a missing one skip (scripts/get-data fetches them).
get_filename_component(AFFORD_DATASETS_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)

include(cmake/AffordTargets.cmake)

if(AFFORD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(AFFORD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# One folder per pipeline stage; data flows one way through them:
# core -> belief -> geometry -> sampling -> hierarchy -> io
#   -> perception (clouds to primitives), fusion (observations) -> selection -> memory
#   -> evaluation (synthetic and labelled-data experiments) -> apps
add_subdirectory(src/core)
add_subdirectory(src/belief)
add_subdirectory(src/geometry)
add_subdirectory(src/sampling)
add_subdirectory(src/hierarchy)
add_subdirectory(src/io)
add_subdirectory(src/fusion)
add_subdirectory(src/selection)
add_subdirectory(src/evaluation)
add_subdirectory(src/memory)
add_subdirectory(src/perception)
add_subdirectory(src/sim)
add_subdirectory(src/oac)
add_subdirectory(src/strategy)
add_subdirectory(src/pilot)
add_subdirectory(apps/afford)
add_subdirectory(examples)
if(AFFORD_BUILD_PYTHON AND NOT AFFORD_SANITIZE)
  add_subdirectory(python)  # the afford Python module, over the public headers
endif()

# cmake --install: binary, headers, libraries, data, CMake package afford::afford.
include(cmake/AffordInstall.cmake)
add_subdirectory(fuzz)
