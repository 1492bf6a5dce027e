# Fuzz targets for every file reader (docs/ROBUSTNESS.md).
#
# Each target is one harness file, fuzz_<name>.cc, defining LLVMFuzzerTestOneInput.
# - With AFFORD_FUZZ=ON (clang, `make fuzz`, scripts/fuzz) it becomes the libFuzzer
#   program fuzz_<name>; the whole build is then instrumented (AFFORD_SANITIZE).
# - In every other build it becomes fuzz_replay_<name>: the harness, a main()
#   that feeds it files, and the reader's own sources compiled again with
#   ASan+UBSan (g++, no clang needed). ctest replays fuzz/regressions/<name> and
#   fuzz/seeds/<name> with it, so every finding stays fixed.
option(AFFORD_FUZZ "Build the libFuzzer targets (clang only; see make fuzz)" OFF)
set(AFFORD_REPLAY_SANITIZE "address,undefined" CACHE STRING
    "Sanitizers of the fuzz replay programs (empty: none)")

# The reader sources are compiled as their library compiles them.
function(afford_copy_compile_settings exe)
  foreach(dep IN LISTS ARGN)
    string(REPLACE "::" "_" lib ${dep})
    target_include_directories(${exe} SYSTEM PRIVATE $<TARGET_PROPERTY:${lib},INCLUDE_DIRECTORIES>)
    target_compile_definitions(${exe} PRIVATE $<TARGET_PROPERTY:${lib},COMPILE_DEFINITIONS>)
    target_compile_options(${exe} PRIVATE $<TARGET_PROPERTY:${lib},COMPILE_OPTIONS>)
  endforeach()
endfunction()

# Sanitizers of the replay programs (ctest) in a normal build.
function(afford_replay_sanitize tgt)
  if(AFFORD_REPLAY_SANITIZE AND NOT AFFORD_SANITIZE AND NOT AFFORD_FUZZ)
    set(san ${AFFORD_REPLAY_SANITIZE})
    if(san MATCHES "undefined" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      string(APPEND san ",float-cast-overflow")  # not part of GCC's "undefined"
    endif()
    target_compile_options(${tgt} PRIVATE -O1 -g -fsanitize=${san}
                           -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(${tgt} PRIVATE -fsanitize=${san})
  endif()
endfunction()

# afford_fuzz_readers(SET SOURCES <reader sources> DEPS <their libraries>)
# The reader sources compiled once (object library fuzz_readers_SET) for the
# replay programs (sanitized) and the standalone fuzz programs.
function(afford_fuzz_readers SET)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    return()
  endif()
  list(TRANSFORM ARG_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
  add_library(fuzz_readers_${SET} OBJECT EXCLUDE_FROM_ALL ${ARG_SOURCES})
  afford_copy_compile_settings(fuzz_readers_${SET} ${ARG_DEPS})
  afford_replay_sanitize(fuzz_readers_${SET})
endfunction()

# afford_add_fuzz_target(NAME READERS <set> DEPS <libraries> [STANDALONE <libraries>])
# STANDALONE: the fuzz program takes the reader objects and links these instead
# of DEPS: the clouds need cloud_io.cc, not the whole perception stage, which
# takes long to build with clang's sanitizers.
function(afford_add_fuzz_target NAME)
  cmake_parse_arguments(ARG "" "READERS" "DEPS;STANDALONE;SEEDS" ${ARGN})
  set(objects)
  if(TARGET fuzz_readers_${ARG_READERS})
    set(objects $<TARGET_OBJECTS:fuzz_readers_${ARG_READERS}>)
  endif()
  if(AFFORD_FUZZ)
    if(ARG_STANDALONE)
      add_executable(fuzz_${NAME} fuzz_${NAME}.cc fuzz_common.cc ${objects})
      afford_copy_compile_settings(fuzz_${NAME} ${ARG_DEPS})
      target_link_libraries(fuzz_${NAME} PRIVATE ${ARG_STANDALONE})
    else()
      add_executable(fuzz_${NAME} fuzz_${NAME}.cc fuzz_common.cc)
      target_link_libraries(fuzz_${NAME} PRIVATE ${ARG_DEPS})
    endif()
    target_link_options(fuzz_${NAME} PRIVATE -fsanitize=fuzzer)
    return()
  endif()
  if(NOT AFFORD_BUILD_TESTS)
    return()
  endif()
  set(exe fuzz_replay_${NAME})
  add_executable(${exe} fuzz_${NAME}.cc fuzz_common.cc replay_main.cc ${objects})
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS})
  afford_copy_compile_settings(${exe} ${ARG_DEPS})
  afford_replay_sanitize(${exe})
  set(dirs)
  foreach(d IN ITEMS fuzz/regressions/${NAME} fuzz/seeds/${NAME} ${ARG_SEEDS})
    if(EXISTS ${PROJECT_SOURCE_DIR}/${d})
      list(APPEND dirs ${PROJECT_SOURCE_DIR}/${d})
    endif()
  endforeach()
  add_test(NAME ${exe} COMMAND ${exe} ${dirs} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # alloc_dealloc_mismatch: PCL's Eigen operator new vs our delete (cmake/AffordTargets.cmake).
  set_tests_properties(${exe} PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT
    "ASAN_OPTIONS=alloc_dealloc_mismatch=0:detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endfunction()

if(AFFORD_FUZZ)  # PCL for the standalone cloud targets (as in src/perception)
  if(NOT TARGET MPI::MPI_C)
    add_library(MPI::MPI_C INTERFACE IMPORTED)
  endif()
  find_package(PCL 1.10 REQUIRED COMPONENTS common io)
  find_package(mujoco 2.2 REQUIRED)  # the standalone world target
endif()
afford_fuzz_readers(clouds SOURCES src/perception/cloud_io.cc src/perception/cloud_header.cc
                    DEPS afford::perception)
afford_fuzz_readers(primitives SOURCES src/io/primitives_json.cc DEPS afford::io)
afford_fuzz_readers(hierarchy SOURCES src/hierarchy/hierarchy.cc DEPS afford::hierarchy)
afford_fuzz_readers(robot SOURCES src/hierarchy/embodiment.cc DEPS afford::hierarchy)
# The preset reader and the option checks it calls (options.cc) are free of PCL.
afford_fuzz_readers(preset SOURCES src/perception/preset.cc src/perception/options.cc
                    DEPS afford::perception)
afford_fuzz_readers(world SOURCES src/sim/world.cc DEPS afford::sim)

set(cloud_libs afford::core Eigen3::Eigen ${PCL_LIBRARIES})
afford_add_fuzz_target(pcd READERS clouds DEPS afford::perception STANDALONE ${cloud_libs})
afford_add_fuzz_target(ply READERS clouds DEPS afford::perception STANDALONE ${cloud_libs})
afford_add_fuzz_target(primitives READERS primitives DEPS afford::io SEEDS data/scenes)
afford_add_fuzz_target(hierarchy READERS hierarchy DEPS afford::hierarchy SEEDS data/hierarchy)
afford_add_fuzz_target(robot READERS robot DEPS afford::hierarchy SEEDS data/robots)
afford_add_fuzz_target(preset READERS preset DEPS afford::perception SEEDS data/presets
                       STANDALONE afford::core Eigen3::Eigen nlohmann_json::nlohmann_json)
# The pose list reader is cloud_io.cc's (it parses poses as `--pose` does).
afford_add_fuzz_target(poses READERS clouds DEPS afford::perception STANDALONE ${cloud_libs})
# world.cc alone: the MJCF loader needs MuJoCo and core, not the camera or perception.
afford_add_fuzz_target(world READERS world DEPS afford::sim
                       STANDALONE afford::core Eigen3::Eigen mujoco::mujoco nlohmann_json::nlohmann_json)

# Every malformed input through the command line, bounded in memory and time
# (fuzz/cli_robustness_test.sh); ../shared/data/robustness too when present.
if(AFFORD_BUILD_TESTS AND NOT AFFORD_FUZZ)
  add_test(NAME cli_robustness_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_robustness_test.sh $<TARGET_FILE:afford>
                   ${PROJECT_SOURCE_DIR} ${AFFORD_DATASETS_DEFAULT}/robustness)
  set_tests_properties(cli_robustness_test PROPERTIES LABELS fuzz TIMEOUT 600)
  if(AFFORD_SANITIZE)  # sanitizers reserve terabytes of address space
    set_tests_properties(cli_robustness_test PROPERTIES ENVIRONMENT
      "AFFORD_TEST_MEM_KB=unlimited;ASAN_OPTIONS=alloc_dealloc_mismatch=0")
  endif()
endif()
