# maherp::sim: the reaching data generator (muscle-driven 3-DOF arm, iLQR reaches, data-set writer).
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(Threads REQUIRED)
maherp_library(NAME sim SOURCES ${sim_sources}
  PUBLIC_DEPS maherp::dataset maherp::filter maherp::png Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS ${MAHERP_OPENCV_DRAW_LIBS} nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(maherp_sim PRIVATE ${OpenCV_INCLUDE_DIRS} ${PROJECT_BINARY_DIR}/generated)
