# The libraries under src/, one target per layer, each linking only the layers below it (the
# README's "Layers"; scripts/check_layers.sh checks that no include points upward):
#
#   biotrack_base        core/, io/            numbers, errors, hashes, files, CSV, JSON fields
#   biotrack_control     model/, reference/,   the robot, references, the laws and neurons,
#                        control/, estimation/ the filters (Eigen only)
#   biotrack_controller  runtime/              the per-sample controller that ships
#   biotrack_config      config/               configs: read, write, schema, built into the above
#   biotrack_deploy      deploy/               deployment files: export, check, load
#   biotrack_sim         sim/                  the simulator (SUNDIALS)
#   biotrack_campaign    campaign/             Monte Carlo campaigns and their files
#   biotrack_workflows   workflows/            run folders, tune into a folder (over tuning)
#
# biotrack_core is all of them (what tests, tools and the installed biotrack::core link).
function(biotrack_layer name)
  cmake_parse_arguments(ARG "" "" "DIRS;PUBLIC;PRIVATE" ${ARGN})
  set(sources "")
  foreach(dir ${ARG_DIRS})
    file(GLOB dir_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/${dir}/*.cc)
    list(APPEND sources ${dir_sources})
  endforeach()
  biotrack_library(${name} SOURCES ${sources} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

biotrack_layer(biotrack_base DIRS core io PUBLIC nlohmann_json::nlohmann_json Threads::Threads)
# An enum written to JSON must say which word it is (RunStatusName...): nlohmann would otherwise
# write its number without a word of warning.
target_compile_definitions(biotrack_base PUBLIC JSON_DISABLE_ENUM_SERIALIZATION=1)
biotrack_layer(biotrack_control DIRS model reference control estimation
  PUBLIC biotrack_base Eigen3::Eigen)
biotrack_layer(biotrack_controller DIRS runtime PUBLIC biotrack_control)
biotrack_layer(biotrack_config DIRS config PUBLIC biotrack_controller yaml-cpp)
biotrack_layer(biotrack_deploy DIRS deploy PUBLIC biotrack_config)
biotrack_layer(biotrack_sim DIRS sim
  PUBLIC biotrack_config
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense SUNDIALS::sunnonlinsolfixedpoint)
biotrack_layer(biotrack_campaign DIRS campaign PUBLIC biotrack_sim)
# Above tuning (tuning/CMakeLists.txt): the workflows the command and the Python module share.
biotrack_layer(biotrack_workflows DIRS workflows PUBLIC biotrack_tuning biotrack_sim)

add_library(biotrack_core INTERFACE)
target_link_libraries(biotrack_core INTERFACE biotrack_workflows biotrack_campaign biotrack_deploy
                      biotrack_sim biotrack_config biotrack_controller biotrack_control
                      biotrack_base)

# The deployed controller behind a C ABI (src/runtime_c/biotrack_runtime.h): one shared library
# a robot links or loads (ctypes, dlopen). It links the controller and the deployment reader, not
# the simulator. Only the biotrack_* C symbols are exported; the C++ inside stays private to it.
add_library(biotrack_runtime SHARED ${CMAKE_CURRENT_SOURCE_DIR}/runtime_c/biotrack_runtime.cc)
target_include_directories(biotrack_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/runtime_c> $<INSTALL_INTERFACE:include>)
target_compile_options(biotrack_runtime PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(biotrack_runtime PRIVATE biotrack_deploy biotrack_controller)
target_link_options(biotrack_runtime PRIVATE -Wl,--exclude-libs,ALL -Wl,--as-needed)
set_target_properties(biotrack_runtime PROPERTIES C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
