# The `sacrwb` Python module (docs/python.md), built into build/python so that
# `PYTHONPATH=build/python python3 -c "import sacrwb"` works. pybind11 and the interpreter come
# from Debian (scripts/setup.sh).
pybind11_add_module(sacrwb_python sacrwb_module.cpp parallel_env.cpp vector_env.cpp)
set_target_properties(sacrwb_python PROPERTIES OUTPUT_NAME sacrwb
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(sacrwb_python PRIVATE sacrwb::experiment sacrwb_commit)

# The numpy reader and forward pass of exported policies, importable next to the module.
configure_file(sacrwb_numpy.py ${PROJECT_BINARY_DIR}/python/sacrwb_numpy.py COPYONLY)

# The module's contract, with Debian's pytest and numpy (scripts/setup.sh installs them); the
# C++ rollout the Python one must equal bit for bit, and the CLI for the exported policy.
if(SACRWB_BUILD_TESTS)
  add_executable(reference_rollout tests/reference_rollout.cpp)
  set_target_properties(reference_rollout PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                     ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(reference_rollout PRIVATE sacrwb::experiment)
  add_test(NAME Python.ParallelEnvContract
           COMMAND ${SACRWB_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.ParallelEnvContract PROPERTIES LABELS unit
                       ENVIRONMENT
                       "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SACRWB_REFERENCE_ROLLOUT=$<TARGET_FILE:reference_rollout>;SACRWB_CLI=$<TARGET_FILE:sacrwb>;SACRWB_MODELS=${PROJECT_SOURCE_DIR}/models")
endif()
