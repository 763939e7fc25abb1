# libFuzzer targets of the loaders (tools/fuzz.sh builds and runs them). The libraries they link
# are built in the same build folder with -fsanitize=address,undefined (ARMSCYE_SANITIZE) and
# -fsanitize=fuzzer-no-link, so the fuzzer sees coverage of our code and ASan/UBSan check it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "ARMSCYE_BUILD_FUZZERS needs clang (libFuzzer); no fuzz targets built")
  return()
endif()

add_custom_target(armscye_fuzzers)

function(armscye_add_fuzzer name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  armscye_target_defaults(${name})
  target_compile_definitions(${name} PRIVATE ARMSCYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(armscye_fuzzers ${name})
endfunction()

armscye_add_fuzzer(csv_table_fuzz armscye::io)
armscye_add_fuzzer(posture_csv_fuzz armscye::io)
armscye_add_fuzzer(demonstration_csv_fuzz armscye::io)
armscye_add_fuzzer(model_json_fuzz armscye::io)
armscye_add_fuzzer(npy_fuzz armscye::io)
# The sweep spec loader is new; its target follows it in when it exists.
if(EXISTS ${PROJECT_SOURCE_DIR}/engine/io/sweep_spec.hpp)
  armscye_add_fuzzer(sweep_spec_fuzz armscye::io)
endif()
if(ARMSCYE_BUILD_ENGINE)
  armscye_add_fuzzer(garment_mesh_fuzz armscye::engine)
  armscye_add_fuzzer(garment_material_fuzz armscye::engine)
  armscye_add_fuzzer(scenario_fuzz armscye::engine)
endif()
