cmake_minimum_required(VERSION 3.25)
project(biotrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIOTRACK_WERROR "Treat warnings as errors" OFF)
option(BIOTRACK_BUILD_TESTS "Build the test suite" ON)
option(BIOTRACK_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(BIOTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BIOTRACK_FUZZ "Build the libFuzzer targets (clang only; implies the sanitizers)" OFF)

set(BIOTRACK_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(BIOTRACK_WERROR)
  list(APPEND BIOTRACK_WARNINGS -Werror)
endif()
# A unity build (the tests' always, everything's with -DCMAKE_UNITY_BUILD=ON, as
# scripts/san_build.sh configures) includes the .cc files into one, so GCC takes their anonymous
# namespaces for a header's and warns on every class that holds one of their types.
set(BIOTRACK_UNITY_WARNINGS)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(BIOTRACK_UNITY_WARNINGS -Wno-subobject-linkage)
endif()
if(CMAKE_UNITY_BUILD)
  list(APPEND BIOTRACK_WARNINGS ${BIOTRACK_UNITY_WARNINGS})
endif()
# No path of the source tree in what is built (the file of an internal-error message, debug
# information): files are named from the source root, wherever the tree was cloned.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)
if(BIOTRACK_FUZZ)
  set(BIOTRACK_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(BIOTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense sunnonlinsolfixedpoint)
find_package(NLopt 2.7 REQUIRED CONFIG NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_path(MUPARSER_INCLUDE_DIR muParser.h PATH_SUFFIXES muParser REQUIRED)
find_library(MUPARSER_LIBRARY muparser REQUIRED)

# The git revision goes into every tuned config's provenance block.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE BIOTRACK_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE _git_rc)
if(NOT _git_rc EQUAL 0)
  set(BIOTRACK_GIT_REVISION "unknown")
endif()
configure_file(src/biotrack/core/version.h.in ${CMAKE_BINARY_DIR}/generated/biotrack/core/version.h @ONLY)

# Every library of the project gets the same include roots, so includes read
# "biotrack/<area>/<file>.h" everywhere.
function(biotrack_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(${name} PRIVATE ${BIOTRACK_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

add_subdirectory(src)
add_subdirectory(tuning)
add_subdirectory(analysis)
add_subdirectory(app)

# Install: the libraries, their headers (with the generated version.h), the command, the report
# script beside it, and a CMake package exporting biotrack::biotrack (all libraries),
# biotrack::core, biotrack::tuning, biotrack::analysis and biotrack::runtime (the C ABI of the
# deployed controller, libbiotrack_runtime.so).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_library(biotrack_sdk INTERFACE)
target_link_libraries(biotrack_sdk INTERFACE biotrack_analysis biotrack_tuning biotrack_core)
set_target_properties(biotrack_sdk PROPERTIES EXPORT_NAME biotrack)
set_target_properties(biotrack_core PROPERTIES EXPORT_NAME core)
set_target_properties(biotrack_tuning PROPERTIES EXPORT_NAME tuning)
set_target_properties(biotrack_analysis PROPERTIES EXPORT_NAME analysis)
set_target_properties(biotrack_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS biotrack_base biotrack_control biotrack_controller biotrack_config biotrack_deploy
                biotrack_sim biotrack_campaign biotrack_workflows biotrack_core biotrack_tuning
                biotrack_analysis biotrack_sdk biotrack_runtime
        EXPORT biotrackTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS biotrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS scripts/biotrack_report.py DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(root src tuning analysis)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${root}/biotrack)
    # The public headers only: those under an area's internal/ are how the libraries are built
    # (no public header includes one: scripts/check_layers.sh).
    install(DIRECTORY ${root}/biotrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            FILES_MATCHING PATTERN "*.h" PATTERN "internal" EXCLUDE)
  endif()
endforeach()
install(FILES src/runtime_c/biotrack_runtime.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/biotrack/core/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/biotrack/core)
set(BIOTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/biotrack)
install(EXPORT biotrackTargets NAMESPACE biotrack:: DESTINATION ${BIOTRACK_CMAKE_DIR})
configure_package_config_file(cmake/biotrackConfig.cmake.in
  ${CMAKE_BINARY_DIR}/biotrackConfig.cmake INSTALL_DESTINATION ${BIOTRACK_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/biotrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/biotrackConfig.cmake ${CMAKE_BINARY_DIR}/biotrackConfigVersion.cmake
        DESTINATION ${BIOTRACK_CMAKE_DIR})

if(BIOTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(examples/runtime)
if(BIOTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(BIOTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()
# The Python module (python/CMakeLists.txt): on when pybind11 and python3's headers are found.
add_subdirectory(python)
