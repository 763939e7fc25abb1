find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)

# File formats (posture / demonstration CSV, model and policy JSON): the I/O layer around
# the Eigen-only controllers. Errors name the file, the line or key, and what was expected.
file(GLOB ARMSCYE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(armscye_io ${ARMSCYE_IO_SOURCES})
add_library(armscye::io ALIAS armscye_io)
target_include_directories(armscye_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(armscye_io PUBLIC armscye::controllers nlohmann_json::nlohmann_json yaml-cpp)
armscye_target_defaults(armscye_io)

# Command-line tools: one program per tools/cli/*.cpp. Without the engine, the ones that need
# only the I/O layer (armscye-mesh loads meshes through the engine).
if(ARMSCYE_BUILD_ENGINE)
  armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli
    LIBS armscye::engine armscye::io armscye::controllers CLI11::CLI11)
  # Heat maps of sweep summaries are drawn through the engine's figures.
  target_compile_definitions(armscye-sweep PRIVATE ARMSCYE_WITH_ENGINE=1)
else()
  armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli EXCLUDE armscye-mesh
    LIBS armscye::io armscye::controllers CLI11::CLI11)
endif()
