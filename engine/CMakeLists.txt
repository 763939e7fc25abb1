# The twin, one folder and one library per layer. Each layer includes only the layers below it
# (checked by test/layering: tools/check_layers.cmake):
#
#   studies   what experiments share: many episodes side by side, outcome statistics, the
#             convergence study, the search for a material (each candidate in a child process)
#   episode   scenario files, the episode loop, its judge and recorder, episode pictures/reports
#   sim       Bullet cloth, garments (assimp), human arm, Pandas (urdfdom + KDL), FCL, soft hand
#   report    images, figures and heat maps (OpenCV only: no physics)
#   batch     child-process runs (experiments, calibration, sweeps), one set of failure labels
#             (below sim in the build, used from studies up)
#   io        file formats, the strict YAML reader, the error types
#   controllers (top-level folder, Eigen only)
#
# Without ARMSCYE_BUILD_ENGINE only io and batch are built (the tools that need no physics).
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

# A layer is installed with its headers (include/armscye/engine/<layer>/) into an export set:
# armscyeIoTargets (component io: io, batch) or armscyeEngineTargets (component engine).
function(armscye_add_layer name)
  cmake_parse_arguments(ARG "" "EXPORT" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.hpp)
  add_library(armscye_${name} ${sources})
  add_library(armscye::${name} ALIAS armscye_${name})
  set_target_properties(armscye_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(armscye_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/armscye>)
  target_link_libraries(armscye_${name} PUBLIC ${ARG_LIBS})
  armscye_target_defaults(armscye_${name})
  install(TARGETS armscye_${name} EXPORT ${ARG_EXPORT}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/armscye/engine/${name})
endfunction()

armscye_add_layer(io EXPORT armscyeIoTargets
                  LIBS armscye::controllers nlohmann_json::nlohmann_json yaml-cpp)
armscye_add_layer(batch EXPORT armscyeIoTargets LIBS armscye::io)
install(EXPORT armscyeIoTargets NAMESPACE armscye::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armscye)

# The assets are found at run time (engine/io/asset_dir.hpp): relative to the running program
# (bin/../share/armscye/assets), else the configured prefix. The build tree gets the same layout
# as a link to the source's assets, so its programs and tests find them the same way.
file(RELATIVE_PATH armscye_assets_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/armscye/assets)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/asset_dir.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS ARMSCYE_ASSETS_FROM_BIN="${armscye_assets_from_bin}"
  ARMSCYE_INSTALL_ASSET_DIR="${CMAKE_INSTALL_FULL_DATADIR}/armscye/assets")
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/armscye)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/assets ${PROJECT_BINARY_DIR}/share/armscye/assets SYMBOLIC)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/armscye/assets)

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

armscye_add_layer(report EXPORT armscyeEngineTargets
                  LIBS armscye::io armscye::controllers opencv_core opencv_imgproc ${CMAKE_DL_LIBS})
# OpenCV's encoders (imgcodecs, videoio) in a module of their own, opened by the report layer the
# first time it writes a picture (report/image_codecs.hpp): they link some 220 libraries whose
# loading costs every program about 0.2 s of CPU at start-up, a sweep's short episode more than
# its own run. Built into the build tree's lib/armscye as installed, so programs find it alike.
set(armscye_codecs_dir ${CMAKE_INSTALL_LIBDIR}/armscye)
add_library(armscye_codecs MODULE report/codecs/image_codecs_module.cpp)
target_include_directories(armscye_codecs PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(armscye_codecs PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
armscye_target_defaults(armscye_codecs)
set_target_properties(armscye_codecs PROPERTIES PREFIX "lib" SUFFIX ".so"
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${armscye_codecs_dir})
install(TARGETS armscye_codecs LIBRARY DESTINATION ${armscye_codecs_dir})
add_dependencies(armscye_report armscye_codecs)  # whatever links the layer gets the module built
file(RELATIVE_PATH armscye_codecs_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/armscye)
file(RELATIVE_PATH armscye_codecs_from_assets ${CMAKE_INSTALL_FULL_DATADIR}/armscye/assets
     ${CMAKE_INSTALL_FULL_LIBDIR}/armscye)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/report/image_codecs.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS ARMSCYE_CODECS_FROM_BIN="${armscye_codecs_from_bin}"
  ARMSCYE_CODECS_FROM_ASSETS="${armscye_codecs_from_assets}"
  ARMSCYE_INSTALL_CODECS_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/armscye")
armscye_add_layer(sim EXPORT armscyeEngineTargets
                  LIBS armscye::io armscye::controllers PkgConfig::BULLET
                  assimp::assimp fcl ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} yaml-cpp)
target_include_directories(armscye_sim SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS}
                           ${urdfdom_INCLUDE_DIRS})
armscye_add_layer(episode EXPORT armscyeEngineTargets
                  LIBS armscye::sim armscye::report armscye::io)
armscye_add_layer(studies EXPORT armscyeEngineTargets
                  LIBS armscye::episode armscye::sim armscye::report armscye::batch armscye::io)

# The whole twin in one name, for programs and tests that use every layer.
add_library(armscye_engine INTERFACE)
add_library(armscye::engine ALIAS armscye_engine)
set_target_properties(armscye_engine PROPERTIES EXPORT_NAME engine)
target_link_libraries(armscye_engine INTERFACE armscye::studies)
install(TARGETS armscye_engine EXPORT armscyeEngineTargets)
install(EXPORT armscyeEngineTargets NAMESPACE armscye::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armscye)
