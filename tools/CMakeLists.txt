find_package(CLI11 REQUIRED)

# Command-line tools: one program per tools/cli/*.cpp. Without the engine, the ones that need
# only the I/O and batch layers.
if(ARMSCYE_BUILD_ENGINE)
  armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli EXCLUDE armscye-sweep
    LIBS armscye::engine armscye::io armscye::controllers CLI11::CLI11)
else()
  armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli EXCLUDE armscye-mesh armscye-calibrate
    armscye-sweep LIBS armscye::io armscye::controllers CLI11::CLI11)
endif()

# The sweep runs armscye-dress in child processes and draws heat maps: it needs the batch layer
# and the report layer (when built), never the physics.
armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli ONLY armscye-sweep
  LIBS armscye::batch armscye::io CLI11::CLI11)
if(TARGET armscye::report)
  target_link_libraries(armscye-sweep PRIVATE armscye::report)
  target_compile_definitions(armscye-sweep PRIVATE ARMSCYE_WITH_REPORT=1)
endif()

# The Python package (tools/python): on where Python 3 and pybind11 are found; not in
# sanitizer or fuzzer builds (an instrumented module cannot load into a plain interpreter).
if(ARMSCYE_BUILD_PYTHON AND ARMSCYE_BUILD_ENGINE AND NOT ARMSCYE_SANITIZE
   AND NOT ARMSCYE_BUILD_FUZZERS)
  add_subdirectory(python)
endif()
