# Google Benchmarks: bench/*_bench.cc, one executable each (speed is measured here, never in
# tests). bench/run.sh runs them and writes bench/results/.
find_package(benchmark REQUIRED)
file(GLOB BIOTRACK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${BIOTRACK_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${BIOTRACK_WARNINGS})
  target_compile_definitions(${name} PRIVATE BIOTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE biotrack_analysis biotrack_tuning biotrack_core
                        benchmark::benchmark)
endforeach()
