# libFuzzer harnesses of the parsers that take users' files (docs/checkpoints.md). Each has a
# seed corpus in corpus/NAME; ctest runs each for SACRWB_FUZZ_RUNS inputs (label `fuzz`),
# scripts/fuzz.sh for a million. New inputs go to the build tree, never to corpus/.
set(SACRWB_FUZZ_RUNS 20000 CACHE STRING "Inputs per fuzzer in the ctest run")

function(sacrwb_fuzzer name)
  cmake_parse_arguments(F "" "RUNS" "LIBS" ${ARGN})
  if(NOT DEFINED F_RUNS)
    set(F_RUNS ${SACRWB_FUZZ_RUNS})
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE SACRWB_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  set(work ${CMAKE_CURRENT_BINARY_DIR}/grown/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME Fuzz.${name}
           COMMAND ${name} -runs=${F_RUNS} -seed=1 -timeout=20 -rss_limit_mb=4096
                   -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz)
endfunction()

sacrwb_fuzzer(fuzz_config LIBS sacrwb::experiment)
sacrwb_fuzzer(fuzz_demand LIBS sacrwb::sim)
sacrwb_fuzzer(fuzz_run_dir LIBS sacrwb::core)
# LibTorch's loader crashes on some mutated archives (a finding in LibTorch, docs/checkpoints.md),
# and where depends on the run: ctest replays the seeds only (RUNS 0), scripts/fuzz.sh mutates
# them and sorts each crash into LibTorch's or ours.
sacrwb_fuzzer(fuzz_archive LIBS sacrwb::experiment RUNS 0)
target_include_directories(fuzz_archive PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(fuzz_archive REUSE_FROM sacrwb_nn)
# The seeds of fuzz_archive (fuzz/make_corpus.sh runs it).
add_executable(make_archive_seeds make_archive_seeds.cpp)
target_link_libraries(make_archive_seeds PRIVATE sacrwb::experiment)
target_include_directories(make_archive_seeds PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(make_archive_seeds REUSE_FROM sacrwb_nn)
sacrwb_fuzzer(fuzz_results LIBS sacrwb::report)
