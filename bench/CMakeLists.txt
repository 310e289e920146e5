find_package(benchmark REQUIRED)

add_executable(sim_throughput sim_throughput.cpp)
target_link_libraries(sim_throughput PRIVATE sacrwb::control benchmark::benchmark)
