# The afford Python module (pybind11 + NumPy), over the public headers only
# (docs/PYTHON.md). Debian's python3-pybind11 and python3-numpy are built for
# the system interpreter /usr/bin/python3; another python3 earlier on PATH
# (pyenv, a virtualenv) would import another NumPy or none, so the system one
# is the default. Override with -DPython3_EXECUTABLE=/path/to/python3.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the afford module is built for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)  # Debian: python3-pybind11 (pybind11-dev)

pybind11_add_module(afford_python MODULE module.cc scene.cc memory.cc)
set_target_properties(afford_python PROPERTIES OUTPUT_NAME afford)
target_compile_definitions(afford_python PRIVATE AFFORD_VERSION="${PROJECT_VERSION}")
target_link_libraries(afford_python PRIVATE afford::perception afford::hierarchy afford::io
                      afford::fusion afford::memory afford::selection)

# Python's unittest under ctest, one entry per TestCase class, against the
# interpreter the module was built for.
if(AFFORD_BUILD_TESTS)
  foreach(case Environment Perception Evaluation Fields Memory Errors)
    add_test(NAME python_${case}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/afford_test.py ${case}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${case} PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:afford_python>;PYTHONNOUSERSITE=1;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
