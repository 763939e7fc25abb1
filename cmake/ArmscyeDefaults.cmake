# Compile options shared by every armscye target. Third-party headers come in as SYSTEM
# (imported targets), so -Werror only ever fires on our own code.
function(armscye_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(ARMSCYE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    # GCC 12's -Wmaybe-uninitialized misreads std::string members with default initialisers
    # when a struct holding them is value-initialised and inlined (a known false positive): kept as a
    # warning, not an error, so a real one still shows in the log.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
    endif()
  endif()
endfunction()

if(ARMSCYE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One executable per source file; the file stem is the program name (EXCLUDE: stems to skip;
# ONLY: just these stems).
function(armscye_add_programs dir)
  cmake_parse_arguments(ARG "" "" "LIBS;EXCLUDE;ONLY" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    if(name IN_LIST ARG_EXCLUDE OR (ARG_ONLY AND NOT name IN_LIST ARG_ONLY))
      continue()
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS})
    armscye_target_defaults(${name})
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endfunction()
