# A robot application stepping the recursive filter on-line, built against the installed package.
#
#   cmake -S examples/filter_online -B build/filter_online -DCMAKE_PREFIX_PATH=/where/maherp/is
#   cmake --build build/filter_online
#   build/filter_online/filter_online handover.tables.bin evidence.csv
cmake_minimum_required(VERSION 3.25)
project(filter_online LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(maherp REQUIRED COMPONENTS runtime)

add_executable(filter_online main.cpp)
target_link_libraries(filter_online PRIVATE maherp::runtime)
