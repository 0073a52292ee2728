file(GLOB BIOTRACK_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(biotrack ${BIOTRACK_APP_SOURCES})
target_compile_options(biotrack PRIVATE ${BIOTRACK_WARNINGS})
target_link_libraries(biotrack PRIVATE biotrack_analysis biotrack_tuning biotrack_core CLI11::CLI11)
# `biotrack report` finds biotrack_report.py beside the binary: installed into the same folder,
# and copied beside the build's binary here (re-copied whenever the script changes), so no path
# of the source tree is baked into the binary.
configure_file(${CMAKE_SOURCE_DIR}/scripts/biotrack_report.py
               ${CMAKE_CURRENT_BINARY_DIR}/biotrack_report.py COPYONLY)
