# One test executable per folder of tests/ (tests/<area>/*_test.cc -> biotrack_<area>_tests),
# each test case registered with CTest by gtest_discover_tests.
find_package(GTest REQUIRED)
include(GoogleTest)

set(BIOTRACK_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
file(GLOB BIOTRACK_TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${BIOTRACK_TEST_AREAS})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    continue()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cc)
  if(NOT sources)
    continue()
  endif()
  set(target biotrack_${area}_tests)
  add_executable(${target} ${sources})
  # A folder's tests compile as one or two translation units (CMake's unity build, 8 files per
  # unit): they share gtest's, Eigen's and the configs' headers, and compiling those once per
  # folder takes about a third off the tests' build. Helpers of one file therefore need names
  # no other file of its folder uses (the shared ones live in test_util.h).
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  target_compile_options(${target} PRIVATE ${BIOTRACK_WARNINGS} ${BIOTRACK_UNITY_WARNINGS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    BIOTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    BIOTRACK_BINARY="$<TARGET_FILE:biotrack>"
    BIOTRACK_TEST_DATA_DIR="${BIOTRACK_TEST_DATA_DIR}"
    BIOTRACK_BUILD_DIR="${CMAKE_BINARY_DIR}" BIOTRACK_CMAKE_COMMAND="${CMAKE_COMMAND}")
  target_link_libraries(${target} PRIVATE biotrack_analysis biotrack_tuning biotrack_core
                        GTest::gtest GTest::gtest_main)
  add_dependencies(${target} biotrack)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# Every command of the README's examples, run as written against the built binary.
add_test(NAME ReadmeExamples
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/readme_examples.sh $<TARGET_FILE:biotrack>)
set_tests_properties(ReadmeExamples PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# Every shipped tuning problem tunes to a result that verify and export --check pass at its bound
# (67-73 s for the seven problems; not in sanitizer builds, where the same code runs in biotrack_tuning_tests).
if(NOT BIOTRACK_SANITIZE)
  add_test(NAME ShippedProblemsVerify
           COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_shipped_problems.sh
                   $<TARGET_FILE:biotrack> ${CMAKE_CURRENT_BINARY_DIR}/shipped_problems)
  set_tests_properties(ShippedProblemsVerify PROPERTIES TIMEOUT 600)
endif()

# The report's marks of faults and disturbance steps, and its messages on a malformed verify.json
# (Debian's python3 with matplotlib).
add_test(NAME ReportEvents COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/report_events_test.py
                                   ${CMAKE_SOURCE_DIR}/scripts/biotrack_report.py)
# The pages lead with what decides (verify's margins as deployed, the plant a run drove, a
# campaign's varied parameters), read from the HTML, and Debian's chromium renders them headless
# (scripts/setup.sh installs it). Not in sanitizer builds: it tests the pages, not the binary.
if(NOT BIOTRACK_SANITIZE)
  add_test(NAME ReportPages
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/report_pages_test.py
                   $<TARGET_FILE:biotrack> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_pages)
  set_tests_properties(ReportPages PROPERTIES TIMEOUT 300)
endif()

# The C ABI of libbiotrack_runtime.so through Python's ctypes (Debian's python3, standard
# library only), against sampled runs of the command. Not in sanitizer builds: an instrumented
# library cannot load into an uninstrumented interpreter without the sanitizer runtime preloaded;
# there the same controller runs under the sanitizers in biotrack_runtime_tests and drive_cc.
if(NOT BIOTRACK_SANITIZE)
  add_test(NAME RuntimeCtypes
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/runtime/runtime_ctypes_test.py
                   $<TARGET_FILE:biotrack> $<TARGET_FILE:biotrack_runtime>
                   ${CMAKE_CURRENT_BINARY_DIR}/runtime_ctypes)
  set_tests_properties(RuntimeCtypes PROPERTIES TIMEOUT 300)
endif()
add_dependencies(biotrack_runtime_tests biotrack_runtime)
# docs/config.md is `biotrack schema`'s output; regenerate with `build/app/biotrack schema >
# docs/config.md` after adding a config key.
add_test(NAME ConfigReferenceUpToDate
         COMMAND bash -c "$<TARGET_FILE:biotrack> schema | diff -u ${CMAKE_SOURCE_DIR}/docs/config.md - || { echo 'docs/config.md is out of date: run build/app/biotrack schema > docs/config.md'; exit 1; }")

# No tracked text cites a document the repository does not have (the former internal spec), and
# every "docs/theory.md N" names a section it has; scripts/rewrite_doc_refs.sh fixes the former.
add_test(NAME DocReferences COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_doc_refs.sh ${CMAKE_SOURCE_DIR})

# The layers point down (no include upward; the runtime library holds no simulator or tuner), and
# neither the runtime library nor the command holds a path of the source tree.
add_test(NAME Layers COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_layers.sh ${CMAKE_SOURCE_DIR}
                             $<TARGET_FILE:biotrack_runtime> $<TARGET_FILE:biotrack>)
if(BIOTRACK_SANITIZE)  # its binaries record their sources' paths for the sanitizers' reports
  set_tests_properties(Layers PROPERTIES ENVIRONMENT BIOTRACK_LAYERS_SKIP_PATHS=1)
endif()
