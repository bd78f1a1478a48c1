# A downstream project: finds an installed armplan and links armplan::armplan.
cmake_minimum_required(VERSION 3.20)
project(armplan_consumer LANGUAGES CXX)
find_package(armplan 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE armplan::armplan)
