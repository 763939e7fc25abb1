# A project outside armscye that links the installed controllers library.
cmake_minimum_required(VERSION 3.25)
project(armscye_consumer LANGUAGES CXX)
find_package(armscye REQUIRED)
add_executable(armscye-consumer main.cpp)
target_link_libraries(armscye-consumer PRIVATE armscye::controllers)
