# The `sacrwb` Python module (docs/python.md), built into build/python so that
# `PYTHONPATH=build/python python3 -c "import sacrwb"` works. pybind11 and the interpreter come
# from Debian (scripts/setup.sh).
pybind11_add_module(sacrwb_python sacrwb_module.cpp)
set_target_properties(sacrwb_python PROPERTIES OUTPUT_NAME sacrwb
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(sacrwb_python PRIVATE sacrwb::experiment)

# The module's contract, with Debian's pytest and numpy (scripts/setup.sh installs them).
if(SACRWB_BUILD_TESTS)
  add_test(NAME Python.ParallelEnvContract
           COMMAND ${SACRWB_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.ParallelEnvContract PROPERTIES LABELS unit
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
