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
  # RUNS 0 replays the seed corpus alone (not what other runs grew).
  set(dirs ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(F_RUNS EQUAL 0)
    set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  add_test(NAME Fuzz.${name}
           COMMAND ${name} -runs=${F_RUNS} -seed=1 -timeout=20 -rss_limit_mb=4096
                   -print_final_stats=1 ${dirs})
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz)
endfunction()

sacrwb_fuzzer(fuzz_config LIBS sacrwb::experiment)
sacrwb_fuzzer(fuzz_demand LIBS sacrwb::sim)
sacrwb_fuzzer(fuzz_run_dir LIBS sacrwb::core)
# LibTorch's loader crashes on some mutated archives (a finding in LibTorch, docs/checkpoints.md):
# Fuzz.fuzz_archive replays the seeds (RUNS 0), which must all load; Fuzz.fuzz_archive_mutated
# runs scripts/fuzz.sh's -fork mode for a short fixed count, which replays each crash alone and
# fails on one in sacrwb's code.
sacrwb_fuzzer(fuzz_archive LIBS sacrwb::experiment RUNS 0)
target_include_directories(fuzz_archive PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(fuzz_archive REUSE_FROM sacrwb_nn)
set(SACRWB_FUZZ_ARCHIVE_RUNS 2000 CACHE STRING "Mutated archives in the ctest run")
add_test(NAME Fuzz.fuzz_archive_mutated
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh ${SACRWB_FUZZ_ARCHIVE_RUNS}
                 fuzz_archive)
set_tests_properties(
  Fuzz.fuzz_archive_mutated
  PROPERTIES LABELS fuzz ENVIRONMENT
             "SACRWB_FUZZ_BUILD=${CMAKE_BINARY_DIR};SACRWB_FUZZ_OUT=${CMAKE_CURRENT_BINARY_DIR}/ctest;SACRWB_FUZZ_NO_BUILD=1;SACRWB_JOBS=1;ARCHIVE_SECONDS=300")
# The seeds of fuzz_archive (fuzz/make_corpus.sh runs it).
add_executable(make_archive_seeds make_archive_seeds.cpp)
target_link_libraries(make_archive_seeds PRIVATE sacrwb::experiment)
target_include_directories(make_archive_seeds PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(make_archive_seeds REUSE_FROM sacrwb_nn)
sacrwb_fuzzer(fuzz_results LIBS sacrwb::report)
