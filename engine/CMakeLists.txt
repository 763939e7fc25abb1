# The twin, one folder and one library per layer. Each layer includes only the layers below it
# (checked by test/layering: tools/check_layers.cmake):
#
#   episode   scenario files, the episode loop, its judge and recorder, episode pictures/reports
#   sim       Bullet cloth, garments (assimp), human arm, Pandas (urdfdom + KDL), FCL, soft hand
#   report    images, figures and heat maps (OpenCV only: no physics)
#   batch     child-process runs (experiments, calibration, sweeps), one set of failure labels
#   io        file formats, the strict YAML reader, the error types
#   controllers (top-level folder, Eigen only)
#
# Without ARMSCYE_BUILD_ENGINE only io and batch are built (the tools that need no physics).
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

function(armscye_add_layer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(armscye_${name} ${sources})
  add_library(armscye::${name} ALIAS armscye_${name})
  target_include_directories(armscye_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(armscye_${name} PUBLIC ${ARG_LIBS})
  armscye_target_defaults(armscye_${name})
endfunction()

armscye_add_layer(io LIBS armscye::controllers nlohmann_json::nlohmann_json yaml-cpp)
armscye_add_layer(batch LIBS armscye::io)

if(NOT ARMSCYE_BUILD_ENGINE)
  return()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

armscye_add_layer(report LIBS armscye::io armscye::controllers ${OpenCV_LIBS})
armscye_add_layer(sim LIBS armscye::batch armscye::io armscye::controllers PkgConfig::BULLET
                  assimp::assimp fcl ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} yaml-cpp)
target_include_directories(armscye_sim SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS}
                           ${urdfdom_INCLUDE_DIRS})
# The shipped assets (URDF, garments, policies) are found in the source tree.
target_compile_definitions(armscye_sim PUBLIC ARMSCYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armscye_add_layer(episode LIBS armscye::sim armscye::report armscye::batch armscye::io)

# The whole twin in one name, for programs and tests that use every layer.
add_library(armscye_engine INTERFACE)
add_library(armscye::engine ALIAS armscye_engine)
target_link_libraries(armscye_engine INTERFACE armscye::episode)
