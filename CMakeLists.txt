cmake_minimum_required(VERSION 3.20)
project(armplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARMPLAN_BUILD_TESTS "Build the unit tests" ON)
option(ARMPLAN_BUILD_BENCHMARKS "Build the Google Benchmark harness" ON)
option(ARMPLAN_BUILD_APPS "Build the arm_plan command-line tool" ON)
option(ARMPLAN_BUILD_EXAMPLES "Build the examples (and run them as tests)" ON)
option(BUILD_SHARED_LIBS "Build armplan as a shared library (default: static)" OFF)
option(ARMPLAN_ASSERTIONS "Internal consistency checks in armplan's header code (exported)" OFF)
option(ARMPLAN_BUILD_PYTHON "Build the Python module armplan._armplan (pip install . sets it)" OFF)
option(ARMPLAN_BUILD_FUZZER "Build the libFuzzer harnesses of the scenario and roadmap loaders (clang)" OFF)
set(ARMPLAN_SANITIZE "" CACHE STRING "Sanitizers for our own targets, e.g. address,undefined")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(octomap REQUIRED)  # sensed occupancy (FCL's octrees are OctoMap's)
find_package(ompl REQUIRED)
include(cmake/armplanOmpl.cmake)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(NLopt REQUIRED)
include(cmake/armplanTinyxml.cmake)

# Flags for armplan's own targets only (never for dependencies).
add_library(armplan_warnings INTERFACE)
target_compile_options(armplan_warnings INTERFACE -Wall -Wextra -Wpedantic
  # GCC 12 reports -Wrestrict false positives inside std::string's operator+ (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(ARMPLAN_SANITIZE)
  target_compile_options(armplan_warnings INTERFACE -fsanitize=${ARMPLAN_SANITIZE} -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=all)
  target_link_options(armplan_warnings INTERFACE -fsanitize=${ARMPLAN_SANITIZE})
endif()

# The default scenario is compiled into the library so `arm_plan` works from any directory.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/default.yaml ARMPLAN_DEFAULT_SCENARIO)
configure_file(cmake/default_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS scenarios/default.yaml)

# The run viewer (view.html) inlines three.js from Debian's libjs-three and its own page and
# script, compiled into the library as bytes.
find_path(ARMPLAN_THREE_JS_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
  DOC "Folder of three.js r111 (three.min.js, examples/js/controls/OrbitControls.js)")
if(NOT ARMPLAN_THREE_JS_DIR OR NOT EXISTS ${ARMPLAN_THREE_JS_DIR}/examples/js/controls/OrbitControls.js)
  message(FATAL_ERROR "three.js not found: install Debian's libjs-three (scripts/deps.sh) or set "
                      "ARMPLAN_THREE_JS_DIR to a folder with three.min.js and examples/js/controls")
endif()
set(ARMPLAN_VIEWER_FILES ${ARMPLAN_THREE_JS_DIR}/three.min.js
  ${ARMPLAN_THREE_JS_DIR}/examples/js/controls/OrbitControls.js
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scenario/viewer/view.html
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scenario/viewer/viewer.js)
string(REPLACE ";" "|" ARMPLAN_VIEWER_FILE_ARG "${ARMPLAN_VIEWER_FILES}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
          "-DNAMES=threeJs|orbitControlsJs|viewerPage|viewerJs" "-DFILES=${ARMPLAN_VIEWER_FILE_ARG}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${ARMPLAN_VIEWER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding three.js and the viewer page" VERBATIM)

add_library(armplan
  src/robot/model.cpp
  src/robot/kinematics.cpp
  src/robot/dynamics.cpp
  src/robot/dynamics_batch.cpp
  src/robot/presets.cpp
  src/robot/inverse_kinematics.cpp
  src/robot/urdf.cpp
  src/robot/srdf.cpp
  src/actuation/dc_motor.cpp
  src/actuation/reference_profile.cpp
  src/trajectory/blend_gradient.cpp
  src/trajectory/blend_problem.cpp
  src/trajectory/newton_solver.cpp
  src/trajectory/smooth_trajectory.cpp
  src/trajectory/trajectory_stage.cpp
  src/sim/edge_simulator.cpp
  src/sim/edge_run.cpp
  src/sim/edge_batch.cpp
  src/sim/nominal_energy.cpp
  src/sim/power_quadrature.cpp
  src/collision/world.cpp
  src/collision/base_shapes.cpp
  src/collision/checker.cpp
  src/collision/fcl_pieces.cpp
  src/collision/allowed_pairs.cpp
  src/collision/box_tree.cpp
  src/collision/mesh_io.cpp
  src/collision/motion_check.cpp
  src/collision/occupancy.cpp
  src/collision/point_cloud_io.cpp
  src/collision/voxel_map.cpp
  src/roadmap/roadmap.cpp
  src/roadmap/prm.cpp
  src/roadmap/nearest_neighbors.cpp
  src/roadmap/roadmap_io.cpp
  src/roadmap/roadmap_update.cpp
  src/planning/motion_planner.cpp
  src/planning/attachments.cpp
  src/planning/lazy_evaluation.cpp
  src/planning/world_updates.cpp
  src/scenario/scenario.cpp
  src/scenario/scenario_events.cpp
  src/scenario/scenario_roadmap.cpp
  src/scenario/scenario_robot.cpp
  src/scenario/scenario_world.cpp
  src/scenario/yaml_fields.cpp
  src/scenario/executor.cpp
  src/scenario/event_effects.cpp
  src/scenario/setup.cpp
  src/scenario/smooth_run.cpp
  src/scenario/report.cpp
  src/scenario/viewer.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  src/scenario/summary_json.cpp
  src/scenario/output_folder.cpp
  src/util/abi.cpp
  src/util/chart.cpp
  src/util/parallel.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp
  src/search/graph.cpp
  src/search/edge_costs.cpp
  src/search/heuristics.cpp
  src/search/huge_page_allocator.cpp
  src/search/planner.cpp
  src/search/astar.cpp
  src/search/dstar_lite.cpp
)
add_library(armplan::armplan ALIAS armplan)
# Generated header: armplan/version.hpp.
set(ARMPLAN_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(cmake/version.hpp.in ${ARMPLAN_GENERATED_INCLUDE}/armplan/version.hpp @ONLY)
target_include_directories(armplan PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${ARMPLAN_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(armplan PUBLIC Eigen3::Eigen
  PRIVATE TBB::tbb fcl octomap yaml-cpp armplan::ompl urdfdom::urdfdom_model assimp::assimp NLopt::nlopt
          armplan::tinyxml)
# Warnings and sanitizers as plain options (a link dependency on armplan_warnings would appear,
# empty, in the exported link interface of the static library).
target_compile_options(armplan PRIVATE $<TARGET_PROPERTY:armplan_warnings,INTERFACE_COMPILE_OPTIONS>)
target_link_options(armplan PRIVATE $<TARGET_PROPERTY:armplan_warnings,INTERFACE_LINK_OPTIONS>)
target_compile_features(armplan PUBLIC cxx_std_20)
# The Eigen layout contract (include/armplan/config.hpp): the same alignment and allocator in
# armplan and in every program that includes its headers, whatever their -m flags.
target_compile_definitions(armplan PUBLIC
  EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
if(ARMPLAN_ASSERTIONS)
  target_compile_definitions(armplan PUBLIC ARMPLAN_ENABLE_ASSERTIONS)
endif()
# A 0.y library: minor versions may break the ABI, so the soname carries major.minor.
set_target_properties(armplan PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(ARMPLAN_BUILD_APPS)
  # The benchmark harness behind `arm_plan bench` (part of the command line, not installed).
  add_library(armplan_harness STATIC harness/bench_harness.cpp harness/bench_report.cpp)
  target_include_directories(armplan_harness PUBLIC ${PROJECT_SOURCE_DIR}/harness)
  target_link_libraries(armplan_harness PUBLIC armplan PRIVATE armplan_warnings yaml-cpp)
  string(TOUPPER "${CMAKE_BUILD_TYPE}" _armplan_bt)
  target_compile_definitions(armplan_harness PRIVATE
    ARMPLAN_HARNESS_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_armplan_bt}}"
    ARMPLAN_HARNESS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  add_executable(arm_plan apps/arm_plan.cpp apps/cli_args.cpp)
  target_link_libraries(arm_plan PRIVATE armplan armplan_harness armplan_warnings)
  install(TARGETS arm_plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(ARMPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ARMPLAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(ARMPLAN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(ARMPLAN_BUILD_EXAMPLES)
  function(armplan_example_test name)
    target_link_libraries(${name} PRIVATE armplan_warnings)
    if(ARMPLAN_BUILD_TESTS)
      add_test(NAME Example.${name} COMMAND ${name})
    endif()
  endfunction()
  add_subdirectory(examples)
endif()

if(ARMPLAN_BUILD_FUZZER)
  foreach(target fuzz_scenario fuzz_roadmap fuzz_cli fuzz_urdf)
    add_executable(${target} fuzz/${target}.cpp)
    target_link_libraries(${target} PRIVATE armplan armplan_warnings)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_sources(fuzz_cli PRIVATE apps/cli_args.cpp)
  target_include_directories(fuzz_cli PRIVATE apps)
endif()

# Install and package config: find_package(armplan) → armplan::armplan.
install(TARGETS armplan EXPORT armplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/armplan ${ARMPLAN_GENERATED_INCLUDE}/armplan
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES cmake/armplanOmpl.cmake cmake/armplanTinyxml.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/armplan/scenarios
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.urdf" PATTERN "*.stl")
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(EXPORT armplanTargets NAMESPACE armplan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
configure_package_config_file(cmake/armplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/armplanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
# 0.y: a newer minor version is not compatible (SameMinorVersion); patch releases are.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/armplanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armplanConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/armplanConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armplan)
