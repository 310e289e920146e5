find_package(benchmark REQUIRED)

add_executable(sim_throughput sim_throughput.cpp)
target_link_libraries(sim_throughput PRIVATE sacrwb::control benchmark::benchmark)

if(SACRWB_WITH_SUMO)
  add_executable(backend_compare backend_compare.cpp)
  target_link_libraries(backend_compare PRIVATE sacrwb::control sacrwb::sumo benchmark::benchmark)
endif()

add_executable(sac_update sac_update.cpp)
target_link_libraries(sac_update PRIVATE sacrwb::experiment benchmark::benchmark)
target_precompile_headers(sac_update REUSE_FROM sacrwb_nn)

add_executable(train_episode train_episode.cpp)
target_link_libraries(train_episode PRIVATE sacrwb::experiment)

add_executable(risk_predictor risk_predictor.cpp)
target_link_libraries(risk_predictor PRIVATE sacrwb::experiment benchmark::benchmark)
target_precompile_headers(risk_predictor REUSE_FROM sacrwb_nn)

add_executable(allreduce allreduce.cpp)
target_link_libraries(allreduce PRIVATE sacrwb::experiment)
target_include_directories(allreduce PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(allreduce REUSE_FROM sacrwb_nn)

add_executable(network_scale network_scale.cpp)
target_link_libraries(network_scale PRIVATE sacrwb::control sacrwb::sumo)

# A diagnostic, not a benchmark: 'aim''s grants over one episode (docs/aim.md).
add_executable(aim_requests aim_requests.cpp)
target_link_libraries(aim_requests PRIVATE sacrwb::control)

# Cost per intersection-decision of the lookahead manager (docs/performance.md).
add_executable(lookahead_cost lookahead_cost.cpp)
target_link_libraries(lookahead_cost PRIVATE sacrwb::control)

# The learned ordering policy by imitation of the lookahead manager (docs/ordering.md).
add_executable(ordering_imitation ordering_imitation.cpp)
target_link_libraries(ordering_imitation PRIVATE sacrwb::experiment)
target_include_directories(ordering_imitation PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(ordering_imitation REUSE_FROM sacrwb_nn)
