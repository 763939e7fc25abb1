# A project outside armscye that uses an installation: the controllers alone (what a libfranka
# loop links), and the I/O layer and the engine to load the shipped policy and run an episode of
# the shipped default scenario from the installation's assets.
cmake_minimum_required(VERSION 3.25)
project(armscye_consumer LANGUAGES CXX)
find_package(armscye REQUIRED COMPONENTS controllers io engine)
add_executable(armscye-consumer main.cpp)
target_link_libraries(armscye-consumer PRIVATE armscye::controllers armscye::io armscye::engine)
# The installation's asset folder, from its package config: found however the prefix moved.
target_compile_definitions(armscye-consumer PRIVATE
  ARMSCYE_INSTALLED_ASSETS="${ARMSCYE_ASSET_DIR}")
