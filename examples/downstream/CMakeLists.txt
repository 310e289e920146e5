# Programs of one's own on an installed sacrwb (docs/install.md):
#   cmake -S examples/downstream -B /tmp/aim-episode -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build /tmp/aim-episode && /tmp/aim-episode/aim_episode
# aim_episode runs a rule controller (sacrwb::control, no LibTorch); policy_episode a trained
# policy (sacrwb::experiment, with LibTorch).
# (PREFIX: where `cmake --install` put sacrwb; /usr for the Debian package, no flag needed.)
cmake_minimum_required(VERSION 3.25)
project(aim_episode LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(sacrwb 0.1 REQUIRED)
add_executable(aim_episode aim_episode.cpp)
target_link_libraries(aim_episode PRIVATE sacrwb::control)
add_executable(policy_episode policy_episode.cpp)
target_link_libraries(policy_episode PRIVATE sacrwb::experiment)
# The installed models' folder, from the package: this program is not installed beside them.
target_compile_definitions(policy_episode PRIVATE SACRWB_DATA_DIR="${SACRWB_DATA_DIR}")
