# A program of one's own on an installed sacrwb (docs/install.md):
#   cmake -S examples/downstream -B /tmp/aim-episode -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build /tmp/aim-episode && /tmp/aim-episode/aim_episode
# (PREFIX: where `cmake --install` put sacrwb; /usr for the Debian package, no flag needed.)
cmake_minimum_required(VERSION 3.25)
project(aim_episode LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(sacrwb 0.1 REQUIRED)
add_executable(aim_episode aim_episode.cpp)
target_link_libraries(aim_episode PRIVATE sacrwb::control)
