find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/sacrwb/core/version.h @ONLY)

# Each layer is a library that depends only on the layers above it (DESIGN.md section 2).
add_library(sacrwb_core
  core/config.cpp
  core/csv.cpp
  core/rng.cpp
)
add_library(sacrwb::core ALIAS sacrwb_core)
target_include_directories(sacrwb_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(sacrwb_core PUBLIC sacrwb_options PRIVATE tomlplusplus::tomlplusplus)

add_library(sacrwb_sim
  sim/config.cpp
  sim/demand.cpp
  sim/geometry.cpp
  sim/layout.cpp
  sim/metrics.cpp
  sim/trace.cpp
  sim/world.cpp
  sim/world_stages.cpp
)
add_library(sacrwb::sim ALIAS sacrwb_sim)
target_link_libraries(sacrwb_sim PUBLIC sacrwb::core)

add_library(sacrwb_control
  control/controller.cpp
  control/fcfs.cpp
  control/human.cpp
  control/idm_controller.cpp
  control/runner.cpp
)
add_library(sacrwb::control ALIAS sacrwb_control)
target_link_libraries(sacrwb_control PUBLIC sacrwb::sim)

add_library(sacrwb_cli_lib
  cli/app.cpp
  cli/simulate.cpp
  cli/output.cpp
)
add_library(sacrwb::cli_lib ALIAS sacrwb_cli_lib)
target_link_libraries(sacrwb_cli_lib PUBLIC sacrwb::control CLI11::CLI11
                      nlohmann_json::nlohmann_json)

add_executable(sacrwb cli/main.cpp)
target_link_libraries(sacrwb PRIVATE sacrwb::cli_lib)
