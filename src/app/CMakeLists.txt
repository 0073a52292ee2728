file(GLOB BIOTRACK_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(biotrack ${BIOTRACK_APP_SOURCES})
target_compile_options(biotrack PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(biotrack PRIVATE biotrack_analysis biotrack_tuning biotrack_core CLI11::CLI11)
# `biotrack report` finds scripts/biotrack_report.py beside the binary when installed, here
# in the source tree otherwise.
target_compile_definitions(biotrack PRIVATE BIOTRACK_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
