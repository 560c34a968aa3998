# A program built against an installed dfcont: cmake -S . -B b -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.25)
project(dfcont_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dfcont 0.2 REQUIRED)
add_executable(critical_speed main.cpp)
target_link_libraries(critical_speed PRIVATE dfcont::dfcont)
