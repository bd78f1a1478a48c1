find_package(GTest REQUIRED)
include(GoogleTest)

function(armplan_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE armplan armplan_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

armplan_test(test_robot test_model.cpp test_kinematics.cpp test_dynamics.cpp)
# Own binary: it replaces malloc to count allocations (not under sanitizers).
armplan_test(test_no_alloc test_no_alloc.cpp)
armplan_test(test_search test_search.cpp)
armplan_test(test_sim test_sim.cpp)
armplan_test(test_collision test_collision.cpp)
armplan_test(test_roadmap test_roadmap.cpp)
