# The Python module `maherp` (pybind11): the checker, tables, sampler, filter, predictors, data
# sets and timeline charts from Python and NumPy. Built when Python's headers and pybind11 are
# found; the package folder it builds (python/ in the build tree) is importable as it is.

# A sanitizer build's module could only be loaded into a Python started with the sanitizer's
# runtime preloaded: the asan and fuzz presets build no module.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "maherp: sanitizer flags set; the Python module is not built")
  return()
endif()

# The interpreter: the one given with -DPython3_EXECUTABLE, else the first of `python3` on PATH
# and /usr/bin/python3 that can import NumPy (the tests and the examples need it), else the first
# found.
if(NOT Python3_EXECUTABLE)
  find_program(maherp_python_on_path NAMES python3 NO_CACHE)
  set(maherp_python_candidates ${maherp_python_on_path} /usr/bin/python3)
  foreach(candidate ${maherp_python_candidates})
    if(EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE numpy_missing
                      OUTPUT_QUIET ERROR_QUIET)
      if(numpy_missing EQUAL 0)
        set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "The Python the maherp module is built for")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "maherp: Python headers or pybind11 not found; the Python module is not built "
                 "(apt-get install python3-dev pybind11-dev)")
  return()
endif()
message(STATUS "maherp: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/maherp)
file(GLOB python_binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(maherp_python MODULE ${python_binding_sources})
set_target_properties(maherp_python PROPERTIES OUTPUT_NAME _maherp LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(maherp_python PRIVATE maherp::compiler maherp::runtime maherp::timeline fmt::fmt)
maherp_warnings(maherp_python)
# The pure-Python part of the package, its stubs and marker, beside the extension.
foreach(file __init__.py _maherp.pyi py.typed)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/maherp/${file} ${package_dir}/${file} COPYONLY)
endforeach()

if(MAHERP_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(NOT pytest_missing EQUAL 0)
    message(STATUS "maherp: NumPy or pytest missing for ${Python3_EXECUTABLE}: no Python tests "
                   "(apt-get install python3-numpy python3-pytest)")
  else()
    file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
    foreach(test_file ${python_tests})
      get_filename_component(name ${test_file} NAME_WE)
      add_test(NAME python.${name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
      set_tests_properties(python.${name} PROPERTIES LABELS python
        ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MAHERP_SOURCE_DIR=${PROJECT_SOURCE_DIR};MAHERP_BUILD_DIR=${PROJECT_BINARY_DIR}")
    endforeach()
  endif()
endif()
