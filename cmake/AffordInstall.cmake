# cmake --install build --prefix P puts
#   P/bin/afford                        the command-line program
#   P/include/afford/...                the public headers
#   P/lib/libafford_*.a                 the stage libraries
#   P/share/afford/{robots,hierarchy,presets,scenes,clouds,worlds,oacs}
#   P/lib/cmake/afford/                 the package: find_package(afford 0.2)
# and a downstream project links afford::afford (every stage) or one stage
# (afford::hierarchy, afford::perception, ...). docs/INSTALL.md.
include(CMakePackageConfigHelpers)

# afford::afford: every stage library.
get_property(afford_libraries GLOBAL PROPERTY AFFORD_LIBRARIES)
add_library(afford_library INTERFACE)
add_library(afford::afford ALIAS afford_library)
set_target_properties(afford_library PROPERTIES EXPORT_NAME afford)
target_link_libraries(afford_library INTERFACE ${afford_libraries})
install(TARGETS afford_library EXPORT affordTargets)

install(TARGETS afford RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/afford DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The data folders that exist in this checkout (worlds/ and oacs/ come with
# the simulation stages).
foreach(dir robots hierarchy presets scenes clouds worlds oacs pilot)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/data/${dir})
    install(DIRECTORY data/${dir} DESTINATION ${CMAKE_INSTALL_DATADIR}/afford)
  endif()
endforeach()

set(afford_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/afford)
install(EXPORT affordTargets NAMESPACE afford:: DESTINATION ${afford_cmake_dir})
configure_package_config_file(cmake/affordConfig.cmake.in
  ${PROJECT_BINARY_DIR}/affordConfig.cmake
  INSTALL_DESTINATION ${afford_cmake_dir}
  PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may break the interface, so 0.2 accepts 0.2.* only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/affordConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/affordConfig.cmake ${PROJECT_BINARY_DIR}/affordConfigVersion.cmake
  DESTINATION ${afford_cmake_dir})

# The install test: scripts/test-install installs this build into a temporary
# prefix and builds and runs examples/hello_afford against it.
if(AFFORD_BUILD_TESTS)
  add_test(NAME install_package_test COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-install ${PROJECT_BINARY_DIR})
  set(env "AFFORD_CXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}" "AFFORD_SANITIZE=${AFFORD_SANITIZE}")
  if(AFFORD_SANITIZE MATCHES "address")
    list(APPEND env "ASAN_OPTIONS=alloc_dealloc_mismatch=0")  # as for the unit tests
  endif()
  set_tests_properties(install_package_test PROPERTIES LABELS install ENVIRONMENT "${env}")
endif()
