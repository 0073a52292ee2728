# The two runtime examples, built with the project and run by ctest on an exported file:
#   drive_c  - C99 against the C ABI (libbiotrack_runtime.so), following the file's reference
#   drive_cc - C++17 against biotrack::runtime::Controller, following its own planner
# The C program is left out of sanitizer builds, whose compile options (and runtime) are the
# C++ compiler's; drive_cc runs the same controller there.
if(NOT BIOTRACK_SANITIZE)
  enable_language(C)
  add_executable(drive_c drive.c)
  set_target_properties(drive_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
  target_compile_options(drive_c PRIVATE -Wall -Wextra -Wpedantic
                         $<$<BOOL:${BIOTRACK_WERROR}>:-Werror>)
  target_link_libraries(drive_c PRIVATE biotrack_runtime m)
endif()

add_executable(drive_cc drive.cc)
target_compile_options(drive_cc PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(drive_cc PRIVATE biotrack_core)

if(BIOTRACK_BUILD_TESTS)
  set(_deploy ${CMAKE_CURRENT_BINARY_DIR}/circle_bb_bsmc.json)
  add_test(NAME RuntimeExampleExport
           COMMAND $<TARGET_FILE:biotrack> export ${CMAKE_SOURCE_DIR}/configs/paper/circle_bb_bsmc.yaml
                   --format json --out ${_deploy} --quiet)
  set_tests_properties(RuntimeExampleExport PROPERTIES FIXTURES_SETUP runtime_example_file)
  add_test(NAME RuntimeExampleCxx COMMAND drive_cc ${_deploy} 20)
  set_tests_properties(RuntimeExampleCxx PROPERTIES FIXTURES_REQUIRED runtime_example_file
                       TIMEOUT 60)
  if(NOT BIOTRACK_SANITIZE)
    add_test(NAME RuntimeExampleC COMMAND drive_c ${_deploy} 20)
    set_tests_properties(RuntimeExampleC PROPERTIES FIXTURES_REQUIRED runtime_example_file
                         TIMEOUT 60)
  endif()
endif()
