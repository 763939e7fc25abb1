find_package(CLI11 REQUIRED)
# Runner binaries: one program per experiments/*.cpp.
armscye_add_programs(${CMAKE_CURRENT_SOURCE_DIR}
  LIBS armscye::engine armscye::io armscye::controllers CLI11::CLI11)
