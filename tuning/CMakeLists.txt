file(GLOB_RECURSE BIOTRACK_TUNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biotrack/*.cc)
if(BIOTRACK_TUNING_SOURCES)
  biotrack_library(biotrack_tuning
    SOURCES ${BIOTRACK_TUNING_SOURCES}
    PUBLIC biotrack_analysis biotrack_campaign
    PRIVATE NLopt::nlopt_cxx Ceres::ceres SUNDIALS::cvodes SUNDIALS::nvecserial
            SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense ${MUPARSER_LIBRARY})
  target_include_directories(biotrack_tuning PRIVATE ${MUPARSER_INCLUDE_DIR})
else()
  add_library(biotrack_tuning INTERFACE)
  target_link_libraries(biotrack_tuning INTERFACE biotrack_core)
endif()
