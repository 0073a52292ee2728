# A project that uses an installed biotrack: configure with
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<biotrack install prefix>
cmake_minimum_required(VERSION 3.25)
project(biotrack_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(biotrack CONFIG REQUIRED)

add_executable(biotrack_consumer main.cc)
target_link_libraries(biotrack_consumer PRIVATE biotrack::biotrack)
