# The core layer every stage uses: Result/Status, reading a file, the data
# directory, thread counts, the always-on check, the version.
afford_add_library(core SOURCES check.cc data_dir.cc file.cc result.cc threads.cc version.cc)
target_compile_features(afford_core PUBLIC cxx_std_20)
# ResolveThreads() defers to omp_get_max_threads() as the stages did.
target_link_libraries(afford_core PRIVATE OpenMP::OpenMP_CXX)
# Eigen's heap allocator must match Debian's PCL build in every translation
# unit, afford's and its users' (top-level CMakeLists.txt, DECISIONS 13): the
# definitions travel through afford::core's interface to everything linking afford.
target_compile_definitions(afford_core PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
target_compile_definitions(afford_core PRIVATE
  AFFORD_VERSION="${PROJECT_VERSION}"
  AFFORD_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  AFFORD_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/afford")

afford_add_test(core_test SOURCES core_test.cc DEPS afford::core)
