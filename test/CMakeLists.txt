find_package(GTest REQUIRED)
include(GoogleTest)

# test/<component>/<name>_test.cpp tests <component>/<name>.{hpp,cpp} (component: controllers,
# engine/io, engine/sim, ...); one executable each, so a test that replaces operator new
# (allocation counting) stays isolated. Target engine_sim_cloth_world_test, tests
# engine.sim.ClothWorld.*
function(armscye_add_tests component)
  cmake_parse_arguments(ARG "" "" "LIBS;ONLY" ${ARGN})
  if(NOT ARMSCYE_UNIT_TESTS AND component MATCHES "^(controllers|engine/)")
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    if(ARG_ONLY AND NOT name IN_LIST ARG_ONLY)
      continue()
    endif()
    string(REPLACE "/" "_" target "${component}_${name}")
    string(REPLACE "/" "." prefix "${component}.")
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${target} PRIVATE
      ARMSCYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARMSCYE_BINARY_DIR="${PROJECT_BINARY_DIR}")
    armscye_target_defaults(${target})
    if(ARMSCYE_SANITIZE)
      # The sanitizers watch the code under test (the libraries, -O1 and instrumented); the
      # test's own code builds three times faster unoptimised and without fuzzing coverage, and
      # a third faster again without debug information or UBSan's checks (ASan stays, so a test
      # that corrupts memory is still caught; failures name their file and line regardless).
      target_compile_options(${target} PRIVATE -O0 -g0 -fno-sanitize=undefined
                             $<$<CXX_COMPILER_ID:Clang>:-fno-sanitize=fuzzer-no-link>)
      # One precompiled header of GoogleTest, Eigen and the standard library for every unit
      # test (parsing them is 40 % of an unoptimised test's build): built with the first test,
      # reused by the others, which share its flags. Not for a test that defines a macro before
      # its includes (Eigen's malloc guard, its assert hook): the header would come first.
      file(STRINGS ${src} own_macros REGEX "^#define ")
      if(component MATCHES "^(controllers|engine/)" AND NOT own_macros)
        get_property(pch_owner GLOBAL PROPERTY ARMSCYE_TEST_PCH_OWNER)
        if(pch_owner)
          target_precompile_headers(${target} REUSE_FROM ${pch_owner})
        else()
          target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <Eigen/Dense>
                                    <Eigen/Geometry> <filesystem> <functional> <map> <memory>
                                    <string> <vector>)
          set_property(GLOBAL PROPERTY ARMSCYE_TEST_PCH_OWNER ${target})
        endif()
      endif()
    endif()
    gtest_discover_tests(${target} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  endforeach()
endfunction()

armscye_add_tests(controllers LIBS armscye::controllers)
armscye_add_tests(engine/io LIBS armscye::io)
armscye_add_tests(engine/batch LIBS armscye::batch)
if(ARMSCYE_BUILD_ENGINE)
  # The report and episode tests read images back (the programs encode them through the
  # report layer's codec module and link no encoder themselves).
  find_package(OpenCV REQUIRED COMPONENTS imgcodecs)
  armscye_add_tests(engine/report LIBS armscye::report opencv_imgcodecs)
  armscye_add_tests(engine/sim LIBS armscye::sim)
  armscye_add_tests(engine/episode LIBS armscye::episode opencv_imgcodecs)
  armscye_add_tests(engine/studies LIBS armscye::studies)
  armscye_add_tests(tools LIBS armscye::engine armscye::io)
  armscye_add_tests(experiments LIBS armscye::engine armscye::io)
  # The default episode twice in fresh processes: identical results.json and time series.
  add_test(NAME experiments.determinism
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/determinism_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(experiments.determinism PROPERTIES LABELS "experiments;no_sanitize"
                       TIMEOUT 600)
  # No image or video encoder loaded at start-up; pictures still written (through the module).
  add_test(NAME experiments.startup_libraries
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/startup_libraries_test.sh
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(experiments.startup_libraries PROPERTIES LABELS "experiments")
  # Exit 2 for a scenario that does not validate, 3 for one whose scene cannot be built.
  add_test(NAME experiments.exit_status
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/exit_status_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(experiments.exit_status PROPERTIES LABELS "experiments;no_sanitize")
  # docs/scenario-keys.md's key tables are armscye-dress --keys-markdown's output; on a
  # difference the test prints the command that regenerates them.
  add_test(NAME experiments.scenario_keys_doc
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/scenario_keys_doc_test.sh
                   $<TARGET_FILE:armscye-dress> ${PROJECT_SOURCE_DIR})
  set_tests_properties(experiments.scenario_keys_doc PROPERTIES LABELS "experiments")
  # Every program's --help, usage errors, lists, exit statuses and options (about 5 s).
  add_test(NAME tools.cli_convention
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_convention_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools.cli_convention PROPERTIES LABELS "no_sanitize" TIMEOUT 300)
  # The default episode's geometry_*.npy load with numpy (skipped without numpy).
  add_test(NAME experiments.geometry_numpy
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/geometry_numpy_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(experiments.geometry_numpy PROPERTIES LABELS "experiments;no_sanitize"
                       SKIP_RETURN_CODE 77)
  # The paper's four experiments and the coordination study in quick mode: each must produce its outputs (<= 3 min).
  add_test(NAME experiments.reproduce_quick
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/reproduce_quick_test.sh
                   $<TARGET_FILE:armscye-reproduce> ${PROJECT_BINARY_DIR}/test-tmp/reproduce_quick)
  set_tests_properties(experiments.reproduce_quick PROPERTIES
                       LABELS "experiments;no_sanitize" TIMEOUT 600 RUN_SERIAL TRUE)
  add_test(NAME experiments.coordination_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/coordination_input_test.sh
                   $<TARGET_FILE:armscye-coordination>)
  set_tests_properties(experiments.coordination_input PROPERTIES LABELS "experiments")
  # The convergence study's smoke test: outputs, determinism, bad input, a joint grid (10 s).
  add_test(NAME experiments.convergence_quick
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/convergence_quick_test.sh
                   $<TARGET_FILE:armscye-convergence> ${PROJECT_BINARY_DIR}/test-tmp/convergence_quick)
  set_tests_properties(experiments.convergence_quick PROPERTIES
                       LABELS "experiments;no_sanitize" TIMEOUT 300)
else()
  # Without the engine: the tools tests that need only the I/O layer.
  armscye_add_tests(tools ONLY armscye_sweep_test LIBS armscye::io)
endif()

# No include runs upwards between the layers (and the check catches one that does).
add_test(NAME tools.check_layers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_layers_test.sh
                 ${PROJECT_SOURCE_DIR}/tools/check_layers.sh ${PROJECT_SOURCE_DIR})

# No function body over 80 lines but those tools/function_length_allowlist.txt lists (and the
# check counts a fixture's right).
add_test(NAME tools.check_function_length
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_function_length_test.sh
                 ${PROJECT_SOURCE_DIR}/tools/check_function_length.sh ${PROJECT_SOURCE_DIR})

# armscye-sweep runs this stand-in for armscye-dress in its tests (same command line and
# results.json contract; labels, sleeps, crashes and hangs chosen by scenario keys).
add_executable(armscye_fake_episode tools/fake_episode.cpp)
target_link_libraries(armscye_fake_episode PRIVATE armscye::io)
armscye_target_defaults(armscye_fake_episode)
target_compile_definitions(tools_armscye_sweep_test PRIVATE
  ARMSCYE_FAKE_EPISODE="$<TARGET_FILE:armscye_fake_episode>")
add_dependencies(tools_armscye_sweep_test armscye_fake_episode armscye-sweep)
if(TARGET armscye-dress)  # the real episode program's --check, in the sweep's tests
  target_compile_definitions(tools_armscye_sweep_test PRIVATE
    ARMSCYE_DRESS="$<TARGET_FILE:armscye-dress>")
  add_dependencies(tools_armscye_sweep_test armscye-dress)
endif()

# A real single-node Slurm on localhost (root only; skipped with status 77 otherwise).
add_test(NAME tools.slurm_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/slurm_sweep_test.sh
                 $<TARGET_FILE:armscye-sweep> $<TARGET_FILE:armscye_fake_episode>
                 ${PROJECT_BINARY_DIR}/test-tmp/slurm)
set_tests_properties(tools.slurm_sweep PROPERTIES LABELS "slurm;no_sanitize" SKIP_RETURN_CODE 77
                     TIMEOUT 180 RUN_SERIAL TRUE)

if(ARMSCYE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*_bench.cpp)
  foreach(src IN LISTS bench_sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    set(libs armscye::controllers)
    if(ARMSCYE_BUILD_ENGINE)
      list(APPEND libs armscye::engine armscye::io)
    endif()
    target_link_libraries(${name} PRIVATE ${libs} benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE ARMSCYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    armscye_target_defaults(${name})
  endforeach()
endif()

# The Python package (tools/python): one pytest run per test/tools/python/*_test.py, named
# tools.python.<stem>, against the built package (build/python) and armscye-dress. Skipped
# (not registered) where the module is off or the interpreter has no pytest/numpy.
if(TARGET armscye_python)
  armscye_add_tests(tools/python LIBS armscye_python_core)
  execute_process(COMMAND ${ARMSCYE_PYTHON_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE armscye_pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(armscye_pytest_missing)
    message(STATUS "armscye: Python tests off (${ARMSCYE_PYTHON_EXECUTABLE} lacks pytest or numpy)")
  else()
    file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/python/*_test.py)
    foreach(src IN LISTS py_tests)
      get_filename_component(stem ${src} NAME_WE)
      string(REGEX REPLACE "_test$" "" name ${stem})
      add_test(NAME tools.python.${name}
               COMMAND ${ARMSCYE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${src}
               WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
      set_tests_properties(tools.python.${name} PROPERTIES LABELS "python;no_sanitize"
        ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ARMSCYE_DRESS=$<TARGET_FILE:armscye-dress>;PYTHONDONTWRITEBYTECODE=1"
        TIMEOUT 300)
    endforeach()
  endif()
endif()
