# A robot application's first step: load compiled tables with the installed maherp package.
#
#   cmake -S examples/load_tables -B build/example -DCMAKE_PREFIX_PATH=/where/maherp/is/installed
#   cmake --build build/example
#   build/example/load_tables out/handover.tables.json
cmake_minimum_required(VERSION 3.25)
project(load_tables LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(maherp REQUIRED COMPONENTS runtime)

add_executable(load_tables main.cpp)
target_link_libraries(load_tables PRIVATE maherp::runtime)
