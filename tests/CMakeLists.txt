find_package(GTest REQUIRED)
include(GoogleTest)

function(armplan_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE armplan armplan_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

armplan_test(test_robot test_model.cpp test_kinematics.cpp test_dynamics.cpp)
armplan_test(test_urdf test_urdf.cpp test_mesh.cpp)
target_compile_definitions(test_urdf PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# Own binary: it replaces malloc to count allocations (not under sanitizers).
armplan_test(test_no_alloc test_no_alloc.cpp)
armplan_test(test_search test_search.cpp test_search_structures.cpp)
armplan_test(test_sim test_sim.cpp test_nominal_energy.cpp test_edge_run.cpp)
armplan_test(test_collision test_collision.cpp test_allowed_pairs.cpp test_tool_shapes.cpp
             test_base_shapes.cpp)
target_compile_definitions(test_collision PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
armplan_test(test_chart test_chart.cpp)
armplan_test(test_smooth_trajectory test_smooth_trajectory.cpp)
armplan_test(test_blend_problem test_blend_problem.cpp test_newton_solver.cpp)
armplan_test(test_roadmap test_roadmap.cpp test_roadmap_file.cpp test_nearest_neighbors.cpp)
target_link_libraries(test_roadmap PRIVATE armplan::ompl)  # OMPL's log level
armplan_test(test_scenarios test_scenarios.cpp test_events.cpp)
target_compile_definitions(test_scenarios PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
armplan_test(test_viewer test_viewer.cpp)
target_compile_definitions(test_viewer PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
target_link_libraries(test_viewer PRIVATE yaml-cpp)
armplan_test(test_cli test_cli.cpp)
target_compile_definitions(test_cli PRIVATE ARMPLAN_CLI="$<TARGET_FILE:arm_plan>"
  ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_cli arm_plan)
armplan_test(test_roadmap_update test_roadmap_update.cpp)
armplan_test(test_occupancy test_occupancy.cpp)
target_link_libraries(test_occupancy PRIVATE octomap)  # writes OctoMap files to read back
armplan_test(test_motion_planner test_motion_planner.cpp)
# End-to-end: seeded random scenarios through the arm_plan binary (ARMPLAN_STRESS_RUNS).
armplan_test(test_stress test_stress.cpp)
target_compile_definitions(test_stress PRIVATE ARMPLAN_CLI="$<TARGET_FILE:arm_plan>")
add_dependencies(test_stress arm_plan)
# The benchmark harness behind `arm_plan bench`.
armplan_test(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE armplan_harness)
target_compile_definitions(test_bench PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARMPLAN_CLI="$<TARGET_FILE:arm_plan>")
target_include_directories(test_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(test_bench arm_plan)
armplan_test(test_trajectory_stage test_trajectory_stage.cpp)
target_compile_definitions(test_trajectory_stage PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
armplan_test(test_planner_contracts test_planner_contracts.cpp)
# Own binary: it replaces operator new to fail allocations on purpose.
armplan_test(test_fault_injection test_fault_injection.cpp)
# view.html of the default scenario, the UR5e cell and case 3, opened in headless Chromium
# (offline).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Viewer.OpensOfflineInHeadlessChromium
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/check_viewer.py
          --cli $<TARGET_FILE:arm_plan> --scenarios ${PROJECT_SOURCE_DIR}/scenarios
          --work ${CMAKE_CURRENT_BINARY_DIR}/viewer)
set_tests_properties(Viewer.OpensOfflineInHeadlessChromium PROPERTIES TIMEOUT 600)
