add_library(afford_core INTERFACE)
add_library(afford::core ALIAS afford_core)
target_include_directories(afford_core INTERFACE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_compile_features(afford_core INTERFACE cxx_std_20)
