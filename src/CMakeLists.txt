file(GLOB_RECURSE BIOTRACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/*.cc)
biotrack_library(biotrack_core
  SOURCES ${BIOTRACK_CORE_SOURCES}
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense SUNDIALS::sunnonlinsolfixedpoint)

# The deployed controller behind a C ABI (src/runtime_c/biotrack_runtime.h): one shared library
# a robot links or loads (ctypes, dlopen). Only the biotrack_* C symbols are exported; the C++
# inside (the controller, the deployment reader) stays private to it.
add_library(biotrack_runtime SHARED ${CMAKE_CURRENT_SOURCE_DIR}/runtime_c/biotrack_runtime.cc)
target_include_directories(biotrack_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/runtime_c> $<INSTALL_INTERFACE:include>)
target_compile_options(biotrack_runtime PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(biotrack_runtime PRIVATE biotrack_core)
target_link_options(biotrack_runtime PRIVATE -Wl,--exclude-libs,ALL -Wl,--as-needed)
set_target_properties(biotrack_runtime PROPERTIES C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
