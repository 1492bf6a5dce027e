# Helpers that keep each stage's CMakeLists.txt to a few lines.
include(GNUInstallDirs)
include(GoogleTest)

# afford_add_library(NAME SOURCES ... DEPS ...)
# Defines afford_<NAME> (alias afford::<NAME>, exported as afford::<NAME>)
# with the public include dir, and installs it (cmake/AffordInstall.cmake).
function(afford_add_library NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(afford_${NAME} STATIC ${ARG_SOURCES})
  add_library(afford::${NAME} ALIAS afford_${NAME})
  set_target_properties(afford_${NAME} PROPERTIES EXPORT_NAME ${NAME})
  target_include_directories(afford_${NAME}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)  # a stage's own source-only headers: "<stage>/x.h"
  target_link_libraries(afford_${NAME} PUBLIC ${ARG_DEPS})
  install(TARGETS afford_${NAME} EXPORT affordTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_property(GLOBAL APPEND PROPERTY AFFORD_LIBRARIES afford_${NAME})
endfunction()

# Paths that tests and benchmarks read: the bundled data (source tree) and the
# default of $AFFORD_DATASETS, the real-sensor datasets (../shared/data beside
# the checkout; scripts/get-data fetches them).
function(afford_add_data_paths TARGET)
  target_compile_definitions(${TARGET} PRIVATE
    AFFORD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    AFFORD_DATASETS_DEFAULT="${AFFORD_DATASETS_DEFAULT}")
  target_include_directories(${TARGET} PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()

# afford_add_test(NAME SOURCES ... DEPS ... [LABELS ...])
# One GoogleTest executable per module; every test case is its own CTest test
# (NAME.Suite.Case, labelled LABELS), run in the source tree. A case
# that calls GTEST_SKIP() is reported by ctest as skipped.
function(afford_add_test NAME)
  if(NOT AFFORD_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  afford_add_data_paths(${NAME})
  set(props "")
  if(ARG_LABELS)
    set(props LABELS ${ARG_LABELS})
  endif()
  if(AFFORD_SANITIZE MATCHES "address")
    # PCL's point clouds are allocated by Eigen's aligned operator new (malloc)
    # inside PCL and released by plain operator delete in our instantiations:
    # the same memory functions in glibc, but ASan reports the pairing
    # (docs/PERCEPTION.md, "Eigen alignment"). Every other check stays on.
    # The executor also applies it to test discovery (--gtest_list_tests),
    # which runs at build time outside ctest's environment.
    set(asan_env "ASAN_OPTIONS=alloc_dealloc_mismatch=0")
    set_target_properties(${NAME} PROPERTIES
      CROSSCOMPILING_EMULATOR "${CMAKE_COMMAND};-E;env;${asan_env}")
    list(APPEND props ENVIRONMENT "${asan_env}")
  endif()
  gtest_discover_tests(${NAME}
    TEST_PREFIX "${NAME}."
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES ${props})
endfunction()

# afford_add_benchmark(NAME SOURCES ... DEPS ...)
function(afford_add_benchmark NAME)
  if(NOT AFFORD_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  afford_add_data_paths(${NAME})
  set_target_properties(${NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()
