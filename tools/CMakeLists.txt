find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# File formats (posture / demonstration CSV, model and policy JSON): the I/O layer around
# the Eigen-only controllers. Errors name the file, the line or key, and what was expected.
file(GLOB ARMSCYE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(armscye_io ${ARMSCYE_IO_SOURCES})
add_library(armscye::io ALIAS armscye_io)
target_include_directories(armscye_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(armscye_io PUBLIC armscye::controllers nlohmann_json::nlohmann_json)
armscye_target_defaults(armscye_io)

# Command-line tools: one program per tools/cli/*.cpp.
armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}/cli
  LIBS armscye::engine armscye::io armscye::controllers CLI11::CLI11)
