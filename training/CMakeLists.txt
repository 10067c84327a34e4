# Training (libtorch): the maherp_training library and the maherp-train tool behind `maherp train`.
# Built when MAHERP_BUILD_TRAINING is ON and Debian's libtorch-dev is installed; maherp::runtime
# and the maherp tool never link libtorch.
find_package(Torch QUIET)
if(NOT Torch_FOUND)
  message(STATUS "maherp: libtorch not found, training not built "
                 "(MAHERP_WITH_TRAINING=1 scripts/install-deps.sh installs it)")
  return()
endif()
add_library(maherp_training STATIC src/train.cpp src/torch_backend.cpp)
add_library(maherp::training ALIAS maherp_training)
target_include_directories(maherp_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(maherp_training PUBLIC maherp::runtime PRIVATE torch ${CMAKE_DL_LIBS})
maherp_warnings(maherp_training)
# libtorch's headers trip the stricter warnings; they are not ours to fix.
set_source_files_properties(src/torch_backend.cpp PROPERTIES COMPILE_OPTIONS "-Wno-shadow;-Wno-conversion;-Wno-pedantic;-Wno-unused-parameter")

add_executable(maherp-train src/main.cpp)
target_link_libraries(maherp-train PRIVATE maherp_training maherp_cli_args)
maherp_warnings(maherp-train)
# Beside the maherp executable, where `maherp train` looks for it.
set_target_properties(maherp-train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
install(TARGETS maherp-train RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
