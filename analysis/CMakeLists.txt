file(GLOB_RECURSE BIOTRACK_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/*.cc)
if(BIOTRACK_ANALYSIS_SOURCES)
  biotrack_library(biotrack_analysis
    SOURCES ${BIOTRACK_ANALYSIS_SOURCES}
    PUBLIC biotrack_sim
    PRIVATE NLopt::nlopt_cxx)
else()
  add_library(biotrack_analysis INTERFACE)
  target_link_libraries(biotrack_analysis INTERFACE biotrack_core)
endif()
