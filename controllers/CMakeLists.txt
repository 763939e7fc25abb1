# Hardware-agnostic controllers: Eigen only, so this links into a libfranka control loop.
file(GLOB ARMSCYE_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB ARMSCYE_CONTROLLERS_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
add_library(armscye_controllers ${ARMSCYE_CONTROLLERS_SOURCES})
add_library(armscye::controllers ALIAS armscye_controllers)
set_target_properties(armscye_controllers PROPERTIES EXPORT_NAME controllers)
target_include_directories(armscye_controllers PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/armscye>)
target_link_libraries(armscye_controllers PUBLIC Eigen3::Eigen)
target_compile_features(armscye_controllers PUBLIC cxx_std_20)
armscye_target_defaults(armscye_controllers)
install(TARGETS armscye_controllers EXPORT armscyeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${ARMSCYE_CONTROLLERS_HEADERS}
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/armscye/controllers)
