# Fuzz targets: every tests/fuzz/fuzz_NAME.cpp defines LLVMFuzzerTestOneInput, and its corpus is
# tests/fuzz/corpus/NAME/ (scripts/fuzz.sh finds both the same way).
#
# With MAHERP_BUILD_FUZZ (the `fuzz` preset, clang): libFuzzer executables build/fuzz/tests/fuzz/fuzz_NAME;
# run them through scripts/fuzz.sh [MINUTES], which merges new inputs into the corpus.
# Otherwise (every other build, any compiler): one CTest test per target, fuzz_replay/NAME, that
# feeds each corpus file once to the same entry point, so that past findings stay fixed.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(fuzz_libs maherp::compiler maherp::runtime)
if(TARGET maherp::lsp)
  list(APPEND fuzz_libs maherp::lsp)
else()
  list(REMOVE_ITEM fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_lsp.cpp)
endif()

if(MAHERP_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "the fuzz targets need clang (use the 'fuzz' preset)")
  endif()
  # The same sanitizers as the `fuzz` preset gives the libraries: ASan and UBSan, every UBSan
  # report fatal (a finding, not a line in the log), without the alignment and pointer-overflow
  # checks, which OSS-Fuzz leaves out too. Under clang 14 the coverage instrumentation traces the
  # comparisons of those two checks, one or two at every array access, which cost the
  # parse-and-check target a third of its time; the asan preset's tests (GCC) keep them.
  set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize=alignment,pointer-overflow
                 -fno-sanitize-recover=undefined)
  foreach(src ${fuzz_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${fuzz_flags})
    target_link_options(${name} PRIVATE ${fuzz_flags})
    target_link_libraries(${name} PRIVATE ${fuzz_libs})
  endforeach()
  return()
endif()

foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" corpus ${name})
  set(exe replay_${corpus})
  add_executable(${exe} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_link_libraries(${exe} PRIVATE ${fuzz_libs})
  # A target without its corpus folder fails here, in the test, rather than passing silently.
  add_test(NAME fuzz_replay/${corpus}
           COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz_replay/${corpus} PROPERTIES LABELS "fuzz_replay" TIMEOUT 300)
endforeach()
