find_package(benchmark REQUIRED)

function(armplan_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE armplan armplan_warnings benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/harness)
endfunction()

armplan_bench(bench_dynamics bench_dynamics.cpp)
target_compile_definitions(bench_dynamics PRIVATE ARMPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armplan_bench(bench_search bench_search.cpp)
armplan_bench(bench_sim bench_sim.cpp)
armplan_bench(bench_roadmap bench_roadmap.cpp)
target_link_libraries(bench_roadmap PRIVATE armplan::ompl)  # BM_PrmVsOmpl
armplan_bench(bench_planner bench_planner.cpp)
target_compile_definitions(bench_planner PRIVATE ARMPLAN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
armplan_bench(bench_trajectory bench_trajectory.cpp)
