# The examples: built inside armplan's own build (tests run them), or as a downstream project
# against an installed armplan (cmake -S examples -DCMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET armplan::armplan)
  project(armplan_examples LANGUAGES CXX)
  find_package(armplan 0.1 REQUIRED)
endif()
foreach(example plan_and_print control_loop reuse_roadmap abi_check)
  add_executable(${example} ${CMAKE_CURRENT_SOURCE_DIR}/${example}.cpp)
  target_link_libraries(${example} PRIVATE armplan::armplan)
  if(COMMAND armplan_example_test)
    armplan_example_test(${example})
  endif()
endforeach()
