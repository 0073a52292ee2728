# The Python module `biotrack` (pybind11): build/python/biotrack/ holds the package, so
# PYTHONPATH=build/python makes `import biotrack` work; `cmake --install` puts it into the
# interpreter's dist-packages (site-packages) under CMAKE_INSTALL_PREFIX.
#
# The interpreter defaults to /usr/bin/python3 where it exists (Debian's, which has numpy and
# pybind11 as packages), not whatever python3 comes first on PATH; -DPython3_EXECUTABLE=...
# picks another. The module is off in sanitizer builds: an ASan-instrumented extension cannot be
# loaded into an uninstrumented interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the biotrack module")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(_biotrack_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT BIOTRACK_SANITIZE)
  set(_biotrack_python_default ON)
endif()
option(BIOTRACK_PYTHON "Build the Python module (needs pybind11 and python3's headers)"
       ${_biotrack_python_default})
if(NOT BIOTRACK_PYTHON)
  message(STATUS "biotrack: Python module off (python3 found: ${Python3_FOUND}, pybind11 found: "
                 "${pybind11_FOUND}, sanitizers: ${BIOTRACK_SANITIZE})")
  return()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "BIOTRACK_PYTHON=ON needs python3 with its headers and pybind11 "
                      "(Debian: python3-dev pybind11-dev)")
endif()
message(STATUS "biotrack: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(BIOTRACK_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(biotrack_python MODULE src/module.cc)
target_compile_options(biotrack_python PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(biotrack_python PRIVATE biotrack_analysis biotrack_tuning biotrack_core)
set_target_properties(biotrack_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${BIOTRACK_PYTHON_DIR}/biotrack)

# The pure-Python part of the package, copied beside the extension.
set(_biotrack_py_files __init__.py __init__.pyi py.typed)
set(_biotrack_py_outputs)
foreach(f ${_biotrack_py_files})
  add_custom_command(OUTPUT ${BIOTRACK_PYTHON_DIR}/biotrack/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/${f}
            ${BIOTRACK_PYTHON_DIR}/biotrack/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/${f})
  list(APPEND _biotrack_py_outputs ${BIOTRACK_PYTHON_DIR}/biotrack/${f})
endforeach()
add_custom_target(biotrack_python_files ALL DEPENDS ${_biotrack_py_outputs})
add_dependencies(biotrack_python biotrack_python_files)

# Install under the prefix where that interpreter looks: lib/python3.X/dist-packages on Debian
# (on sys.path for the prefixes /usr and /usr/local), lib/python3.X/site-packages elsewhere.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
    "import sysconfig; p = sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'); print(p.replace('site-packages', 'dist-packages') if sysconfig.get_default_scheme() == 'posix_local' else p)"
  OUTPUT_VARIABLE _biotrack_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(BIOTRACK_PYTHON_INSTALL_DIR ${_biotrack_site} CACHE STRING
    "Where `cmake --install` puts the Python package, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS biotrack_python LIBRARY DESTINATION ${BIOTRACK_PYTHON_INSTALL_DIR}/biotrack)
foreach(f ${_biotrack_py_files})
  install(FILES biotrack/${f} DESTINATION ${BIOTRACK_PYTHON_INSTALL_DIR}/biotrack)
endforeach()

if(BIOTRACK_BUILD_TESTS)
  # pytest on Debian's interpreter, against the build tree's package and command.
  add_test(NAME Python.bindings
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.bindings PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${BIOTRACK_PYTHON_DIR};BIOTRACK_BINARY=$<TARGET_FILE:biotrack>;BIOTRACK_SOURCE_DIR=${CMAKE_SOURCE_DIR};BIOTRACK_BUILD_DIR=${CMAKE_BINARY_DIR};BIOTRACK_CMAKE_COMMAND=${CMAKE_COMMAND};BIOTRACK_PYTHON_INSTALL_DIR=${BIOTRACK_PYTHON_INSTALL_DIR};MPLBACKEND=Agg")
endif()
