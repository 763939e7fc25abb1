find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(yaml-cpp REQUIRED)

# The physics twin: Bullet world, garments, human arm, robots, grasp, FCL, rendering.
file(GLOB ARMSCYE_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(armscye_engine ${ARMSCYE_ENGINE_SOURCES})
add_library(armscye::engine ALIAS armscye_engine)
target_include_directories(armscye_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(armscye_engine SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS}
                           ${urdfdom_INCLUDE_DIRS})
target_link_libraries(armscye_engine
  PUBLIC armscye::controllers armscye::io PkgConfig::BULLET assimp::assimp fcl
         ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} ${OpenCV_LIBS} yaml-cpp)
target_compile_definitions(armscye_engine PUBLIC
  ARMSCYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
armscye_target_defaults(armscye_engine)
