# Helpers that keep each stage's CMakeLists.txt to a few lines.

# afford_add_library(NAME SOURCES ... DEPS ...)
# Defines afford_<NAME> (alias afford::<NAME>) with the public include dir.
function(afford_add_library NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(afford_${NAME} STATIC ${ARG_SOURCES})
  add_library(afford::${NAME} ALIAS afford_${NAME})
  target_include_directories(afford_${NAME} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
  target_link_libraries(afford_${NAME} PUBLIC ${ARG_DEPS})
  target_compile_definitions(afford_${NAME} PUBLIC
    AFFORD_DATA_DIR="${AFFORD_DATA_DIR}"
    AFFORD_SHARED_DATA_DIR="${AFFORD_SHARED_DATA_DIR}")
endfunction()

# afford_add_test(NAME SOURCES ... DEPS ... [LABELS ...])
# One GoogleTest executable per module, registered with CTest.
function(afford_add_test NAME)
  if(NOT AFFORD_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  add_test(NAME ${NAME} COMMAND ${NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(ARG_LABELS)
    set_tests_properties(${NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  if(AFFORD_SANITIZE MATCHES "address")
    # PCL's point clouds are allocated by Eigen's aligned operator new (malloc)
    # inside PCL and released by plain operator delete in our instantiations:
    # the same memory functions in glibc, but ASan reports the pairing
    # (docs/PERCEPTION.md, "Eigen alignment"). Every other check stays on.
    set_tests_properties(${NAME} PROPERTIES ENVIRONMENT "ASAN_OPTIONS=alloc_dealloc_mismatch=0")
  endif()
endfunction()

# afford_add_benchmark(NAME SOURCES ... DEPS ...)
function(afford_add_benchmark NAME)
  if(NOT AFFORD_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()
