find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/sacrwb/core/version.h @ONLY)

# sacrwb::build_commit(): the source tree's commit, checked at every build and rewritten only when
# it changed (cmake/commit_id.cmake); SACRWB_COMMIT names it for a tree that is no git checkout.
# Only the command line and the Python module link it, so a new commit relinks just those.
set(SACRWB_COMMIT "" CACHE STRING "The commit --version prints (default: git describe)")
set(commit_source ${CMAKE_CURRENT_BINARY_DIR}/generated/commit_id.cpp)
add_custom_target(sacrwb_commit_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR} -DOUTPUT=${commit_source}
          -DCOMMIT=${SACRWB_COMMIT} -P ${PROJECT_SOURCE_DIR}/cmake/commit_id.cmake
  BYPRODUCTS ${commit_source}
  VERBATIM)
add_library(sacrwb_commit STATIC ${commit_source})
add_dependencies(sacrwb_commit sacrwb_commit_id)
target_include_directories(sacrwb_commit PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Each layer is a library that links only the layers its row of the table in
# docs/architecture.md names (scripts/layering_check.py checks it).
add_library(sacrwb_core
  core/checkpoint_file.cpp
  core/config.cpp
  core/csv.cpp
  core/data_path.cpp
  core/files.cpp
  core/progress_meter.cpp
  core/rng.cpp
  core/subprocess.cpp
  core/thread_team.cpp
  core/training_log.cpp
)
add_library(sacrwb::core ALIAS sacrwb_core)
# Installed, the headers are under PREFIX/include (cmake/install.cmake).
target_include_directories(sacrwb_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
# The warnings and sanitizers are the build's own: an installed library does not pass them on.
target_link_libraries(sacrwb_core PUBLIC $<BUILD_INTERFACE:sacrwb_options> Threads::Threads
                      ${CMAKE_DL_LIBS} PRIVATE tomlplusplus::tomlplusplus)

add_library(sacrwb_sim
  sim/config.cpp
  sim/demand.cpp
  sim/geometry.cpp
  sim/kinematics.cpp
  sim/layout.cpp
  sim/metric_table.cpp
  sim/metrics.cpp
  sim/network.cpp
  sim/trace.cpp
  sim/world.cpp
  sim/world_stages.cpp
)
add_library(sacrwb::sim ALIAS sacrwb_sim)
target_link_libraries(sacrwb_sim PUBLIC sacrwb::core)

add_library(sacrwb_env
  env/environment.cpp
  env/observation.cpp
  env/outcome_credit.cpp
  env/social_tail.cpp
  env/reward.cpp
  env/shield.cpp
  env/wang.cpp
)
add_library(sacrwb::env ALIAS sacrwb_env)
target_link_libraries(sacrwb_env PUBLIC sacrwb::sim)

# SUMO: network generation always; the libsumo session only with SACRWB_WITH_SUMO.
add_library(sacrwb_sumo sumo/backends.cpp sumo/mirror.cpp sumo/network.cpp sumo/sumo_backend.cpp
                        sumo/sumo_grid.cpp)
add_library(sacrwb::sumo ALIAS sacrwb_sumo)
target_link_libraries(sacrwb_sumo PUBLIC sacrwb::sim)
if(SACRWB_WITH_SUMO)
  target_sources(sacrwb_sumo PRIVATE sumo/session.cpp)
  target_include_directories(sacrwb_sumo SYSTEM PRIVATE ${SUMO_INCLUDE_DIR})
  target_link_libraries(sacrwb_sumo PRIVATE ${SUMO_LIBRARY})
  target_compile_definitions(sacrwb_sumo PUBLIC SACRWB_WITH_SUMO=1)
else()
  target_sources(sacrwb_sumo PRIVATE sumo/session_unavailable.cpp)
endif()

# Figures, the HTML report and the replay page, from result files and recorded frames alone.
# The page assets (report/assets/) are embedded at build time: each file becomes a generated
# source whose function returns its bytes (report/assets.h, cmake/embed_asset.cmake).
set(report_assets replay.html replay.css replay.js report.css)
set(report_asset_sources)
foreach(asset IN LISTS report_assets)
  string(MAKE_C_IDENTIFIER "${asset}" symbol)
  set(input ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/${asset})
  set(output ${CMAKE_CURRENT_BINARY_DIR}/generated/report/${symbol}.cpp)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DSYMBOL=${symbol}
            -DSOURCE_ROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/embed_asset.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_asset.cmake
    COMMENT "Embedding report/assets/${asset}"
    VERBATIM)
  list(APPEND report_asset_sources ${output})
endforeach()
add_library(sacrwb_report
  report/figures.cpp
  report/replay_page.cpp
  report/report.cpp
  ${report_asset_sources}
)
add_library(sacrwb::report ALIAS sacrwb_report)
target_link_libraries(sacrwb_report PUBLIC sacrwb::sim PRIVATE nlohmann_json::nlohmann_json)

# Torch layers: one precompiled header, built once and reused.

add_library(sacrwb_nn nn/ordering_net.cpp nn/risk_transformer.cpp nn/sac_nets.cpp)
add_library(sacrwb::nn ALIAS sacrwb_nn)
target_link_libraries(sacrwb_nn PUBLIC sacrwb::core ${TORCH_LIBRARIES})
target_precompile_headers(sacrwb_nn PRIVATE <torch/torch.h>)

add_library(sacrwb_agents agents/archive_io.cpp agents/collective.cpp agents/dqn.cpp agents/replay.cpp agents/risk.cpp
                          agents/sac.cpp)
add_library(sacrwb::agents ALIAS sacrwb_agents)
target_link_libraries(sacrwb_agents PUBLIC sacrwb::nn)
target_precompile_headers(sacrwb_agents REUSE_FROM sacrwb_nn)

add_library(sacrwb_control
  control/aim.cpp
  control/allway_stop.cpp
  control/controller.cpp
  control/fcfs.cpp
  control/groups.cpp
  control/human.cpp
  control/idm_controller.cpp
  control/lookahead.cpp
  control/ordering.cpp
  control/ordering_observation.cpp
  control/registry.cpp
  control/runner.cpp
  control/signal.cpp
  control/zone_guard.cpp
)
add_library(sacrwb::control ALIAS sacrwb_control)
target_link_libraries(sacrwb_control PUBLIC sacrwb::sim)

add_library(sacrwb_experiment
  experiment/ablate.cpp
  experiment/algorithms.cpp
  experiment/analyze.cpp
  experiment/blas_check.cpp
  experiment/branching.cpp
  experiment/checkpoint.cpp
  experiment/compare.cpp
  experiment/distributed.cpp
  experiment/evaluate.cpp
  experiment/learned_controller.cpp
  experiment/replay.cpp
  experiment/process_group.cpp
  experiment/risk_ranking.cpp
  experiment/run_files.cpp
  experiment/adversary.cpp
  experiment/sac_policy.cpp
  experiment/oracle_filter.cpp
  experiment/ordering_policy.cpp
  experiment/ordering_trainer.cpp
  experiment/shielding.cpp
  experiment/tables.cpp
  experiment/train_config.cpp
  experiment/torch_runtime.cpp
  experiment/trainer.cpp
  experiment/training_env.cpp
  experiment/vector_env.cpp
  experiment/wang_policy.cpp
  experiment/wang_trainer.cpp
)
add_library(sacrwb::experiment ALIAS sacrwb_experiment)
target_link_libraries(sacrwb_experiment PUBLIC sacrwb::agents sacrwb::env sacrwb::control sacrwb::sumo
                      sacrwb::report PRIVATE nlohmann_json::nlohmann_json)
target_precompile_headers(sacrwb_experiment REUSE_FROM sacrwb_nn)

add_library(sacrwb_cli_lib
  cli/app.cpp
  cli/simulate.cpp
  cli/analyze.cpp
  cli/experiments.cpp
  cli/replay.cpp
  cli/report.cpp
  cli/launch.cpp
  cli/learn.cpp
  cli/output.cpp
)
add_library(sacrwb::cli_lib ALIAS sacrwb_cli_lib)
target_link_libraries(sacrwb_cli_lib PUBLIC sacrwb::experiment sacrwb::report CLI11::CLI11
                      nlohmann_json::nlohmann_json PRIVATE sacrwb_commit)

add_executable(sacrwb cli/main.cpp)
target_link_libraries(sacrwb PRIVATE sacrwb::cli_lib)

# Torch-free sources of torch layers skip the precompiled header (cheaper to compile).
set_source_files_properties(
  experiment/ablate.cpp
  experiment/algorithms.cpp experiment/blas_check.cpp experiment/compare.cpp experiment/distributed.cpp
  experiment/evaluate.cpp experiment/learned_controller.cpp experiment/risk_ranking.cpp
  experiment/replay.cpp experiment/run_files.cpp experiment/tables.cpp experiment/train_config.cpp experiment/vector_env.cpp
  PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# c10d's Gloo process group is declared only with USE_C10D_GLOO (Debian's LibTorch has it).
set_source_files_properties(experiment/process_group.cpp PROPERTIES
  COMPILE_DEFINITIONS USE_C10D_GLOO SKIP_PRECOMPILE_HEADERS ON)
