# libFuzzer targets (clang): build with the `fuzz` preset, run e.g.
#   build/fuzz/tests/fuzz/fuzz_check -max_total_time=600 tests/fuzz/corpus/task
#   build/fuzz/tests/fuzz/fuzz_tables_binary -max_total_time=600 tests/fuzz/corpus/tables_binary
#   build/fuzz/tests/fuzz/fuzz_allen -max_total_time=600 tests/fuzz/corpus/csp
#   build/fuzz/tests/fuzz/fuzz_evidence -max_total_time=600 tests/fuzz/corpus/evidence
#   build/fuzz/tests/fuzz/fuzz_model_loader -max_total_time=600 tests/fuzz/corpus/model
# (the binary seeds are `maherp compile --format binary` of tasks/reaching.task,
# tests/lowering/levels.task and a two-label task; the CSP seeds are tests/allen/*.csp and
# `maherp allen --generate` networks of 6 to 40 nodes; the evidence seeds are hand-written CSV
# files over the labels reach, grasp, look and the composite take)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (use the 'fuzz' preset)")
endif()
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE ${fuzz_flags})
  target_link_libraries(${name} PRIVATE maherp::compiler maherp::runtime)
endforeach()
