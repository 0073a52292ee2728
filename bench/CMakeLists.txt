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

# The hand-written baseline of the throughput figures: Boost.Odeint on an inlined right-hand
# side, nothing of biotrack (bench/handwritten/, bench/throughput.sh).
add_executable(paper_circle_odeint ${CMAKE_CURRENT_SOURCE_DIR}/handwritten/paper_circle_odeint.cc)
# -Wno-maybe-uninitialized: GCC 12 warns inside odeint's Fehlberg 7(8) copy constructor.
target_compile_options(paper_circle_odeint PRIVATE ${BIOTRACK_WARNINGS} -Wno-maybe-uninitialized)
# The same right-hand side on SUNDIALS's ARKODE ERK and CVODES Adams, as a user writes them
# (issue 29's first lever, measured in bench/throughput.md); ARKODE is in Debian's libsundials-dev.
if(TARGET SUNDIALS::arkode)
  add_executable(paper_circle_sundials ${CMAKE_CURRENT_SOURCE_DIR}/handwritten/paper_circle_sundials.cc)
  target_compile_options(paper_circle_sundials PRIVATE ${BIOTRACK_WARNINGS})
  target_link_libraries(paper_circle_sundials PRIVATE SUNDIALS::arkode SUNDIALS::cvodes
                        SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint)
endif()
