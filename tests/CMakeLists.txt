find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per layer. Every test carries the ctest label `unit`, except those that take
# several seconds each (whole training runs, several processes, a browser), labelled `slow`.
# Both run by default (scripts/test.sh, CI); `ctest -L unit` is the quick edit-test loop.
set(SACRWB_SLOW_TESTS
  Cli.BadValuesExitTwo Cli.AblateRunsEachTrainingOnSeveralRanks
  Cli.AblateTrainsInParallelReusesRunsAndWritesTheTable Cli.TrainEvalAnalyzeOnATinyRun
  Cli.TrainAndEvalOnSumo Distributed.TwoRanksOnDifferentDataEndWithBitIdenticalParametersAndResume
  Distributed.StalledRankMakesTheOtherExitWithinTheTimeout Distributed.WorldSizeOneIsAPlainRun
  Replay.HeadlessChromiumDrawsEveryVehicleAtTheSeekTime
  Faults.TrainingKilledTwentyTimesEndsBitIdenticalToTheUninterruptedRun
  Faults.ACheckpointWritePastAFileSizeLimitFailsClearlyAndKeepsThePreviousOne
  Faults.DamagedCheckpointsExitTwoNamingTheFileAndOverwriteNothing
  CompareResume.SigintHalfwayThenTheSameCommandRedoesNothingAndEndsWithTheSameTable
  Soak.EveryPolicyOverEveryValueOfEveryAxis OrderingPolicy.ImitatesTheRolloutsOnHeldOutStates
  OrderingPolicy.LabelsBesideHumanDriversCarryTheApproach
  OrderingPolicyTraining.RoundsOfLabelledWorldsResumeBitIdentically
  OrderingPolicyTraining.ATrainedRunDrivesAGridWithoutAControlledCollision)
list(JOIN SACRWB_SLOW_TESTS ":" SACRWB_SLOW_FILTER)

# Each build tree's tests write their scratch files under it (::testing::TempDir()), so two
# checkouts testing on one machine never share a file.
set(SACRWB_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test-tmp/)
file(MAKE_DIRECTORY ${SACRWB_TEST_TMPDIR})

function(sacrwb_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} TEST_FILTER "-${SACRWB_SLOW_FILTER}" DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit ENVIRONMENT "TEST_TMPDIR=${SACRWB_TEST_TMPDIR}")
  gtest_discover_tests(${name} TEST_FILTER "${SACRWB_SLOW_FILTER}" DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS slow ENVIRONMENT "TEST_TMPDIR=${SACRWB_TEST_TMPDIR}")
endfunction()

sacrwb_test(test_core
  SOURCES core/checkpoint_file_test.cpp core/config_test.cpp core/data_path_test.cpp core/rng_test.cpp
          core/subprocess_test.cpp
          core/thread_team_test.cpp core/training_log_test.cpp
  LIBS sacrwb::core)
sacrwb_test(test_sim
  SOURCES sim/idm_test.cpp sim/geometry_test.cpp sim/world_test.cpp sim/demand_test.cpp
          sim/kinematics_test.cpp
  LIBS sacrwb::sim)
sacrwb_test(test_env SOURCES env/env_test.cpp env/shield_test.cpp LIBS sacrwb::env)
sacrwb_test(test_agents SOURCES agents/sac_test.cpp agents/risk_test.cpp LIBS sacrwb::agents)
target_precompile_headers(test_agents REUSE_FROM sacrwb_nn)
sacrwb_test(test_experiment SOURCES experiment/experiment_test.cpp
  experiment/shield_training_test.cpp experiment/manager_test.cpp
  experiment/counterfactual_test.cpp experiment/network_learning_test.cpp
  experiment/resume_wrap_test.cpp experiment/nonfinite_policy_test.cpp
  experiment/vector_env_test.cpp experiment/parallel_for_test.cpp
  experiment/learned_algorithm_test.cpp experiment/adversary_test.cpp
  experiment/soak_test.cpp experiment/risk_ranking_test.cpp experiment/oracle_filter_test.cpp
  experiment/ordering_policy_test.cpp
  experiment/ordering_training_test.cpp
  # LearnedAlgorithm.* trains and evaluates through the command line's own code.
  LIBS sacrwb::experiment sacrwb::cli_lib)
target_include_directories(test_experiment PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
# Manager.ShippedModelUsesTheDefaultScenarioAndDrivesSafely reads models/safe-sac.
target_compile_definitions(test_experiment PRIVATE SACRWB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sacrwb_test(test_control SOURCES control/controllers_test.cpp control/zone_guard_test.cpp
  control/groups_test.cpp control/network_test.cpp control/metric_table_test.cpp
  control/lookahead_test.cpp control/ordering_observation_test.cpp
  LIBS sacrwb::control)
# AllwayStop.IsShownVerbatimInTheHowTo compares the how-to with the compiled example.
target_compile_definitions(test_control PRIVATE SACRWB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sacrwb_test(test_cli SOURCES cli/cli_test.cpp cli/fault_test.cpp cli/compare_resume_test.cpp
  LIBS sacrwb::core)
target_compile_definitions(test_cli PRIVATE SACRWB_BINARY="$<TARGET_FILE:sacrwb>")
add_dependencies(test_cli sacrwb)
# Bad input and the messages that name it, through the real binary.
sacrwb_test(test_inputs SOURCES cli/input_test.cpp LIBS sacrwb::core)
target_compile_definitions(test_inputs PRIVATE SACRWB_BINARY="$<TARGET_FILE:sacrwb>")
add_dependencies(test_inputs sacrwb)
if(SACRWB_WITH_SUMO)  # netconvert and libsumo come with the same package
  sacrwb_test(test_sumo SOURCES sumo/sumo_test.cpp LIBS sacrwb::sumo sacrwb::control sacrwb::env)
endif()
sacrwb_test(test_replay SOURCES experiment/replay_test.cpp LIBS sacrwb::experiment)
sacrwb_test(test_report SOURCES report/report_test.cpp report/replay_page_test.cpp
  LIBS sacrwb::report)
# The page assets are compared with the files they are embedded from.
target_compile_definitions(test_report PRIVATE
                           SACRWB_ASSETS_DIR="${PROJECT_SOURCE_DIR}/src/report/assets")
sacrwb_test(test_distributed SOURCES experiment/distributed_test.cpp LIBS sacrwb::experiment)
target_include_directories(test_distributed PRIVATE ${PROJECT_SOURCE_DIR}/src/experiment)
target_precompile_headers(test_distributed REUSE_FROM sacrwb_nn)
target_compile_definitions(test_distributed PRIVATE SACRWB_BINARY="$<TARGET_FILE:sacrwb>")
add_dependencies(test_distributed sacrwb)

# docs/results.md is generated from the committed results/ files: it must be what the script
# makes of them, byte for byte.
add_test(NAME ResultsDoc.IsGeneratedFromTheCommittedResults
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/results_doc.sh --check)
set_tests_properties(ResultsDoc.IsGeneratedFromTheCommittedResults PROPERTIES LABELS unit)

# Every command in the README's and docs/cookbook.md's code blocks still parses: subcommands,
# flags, --set keys and the files each reads (scripts/readme_check.py).
add_test(NAME ReadmeCheck.EveryDocumentedCommandParses
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/readme_check.py
                 --binary $<TARGET_FILE:sacrwb>)
set_tests_properties(ReadmeCheck.EveryDocumentedCommandParses PROPERTIES LABELS unit)

# The layering: src/CMakeLists.txt, every #include in src/ and include/, and the README's diagram
# follow the dependency table in docs/architecture.md (scripts/layering_check.py).
add_test(NAME Layering.FollowsTheTableInArchitectureMd
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/layering_check.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(Layering.FollowsTheTableInArchitectureMd PROPERTIES LABELS unit)

# No function in src/experiment, src/cli or src/sumo over 80 lines: orchestrators read as named
# steps (scripts/function_length_check.py).
add_test(NAME FunctionLength.OrchestratorsAreNamedSteps
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/function_length_check.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(FunctionLength.OrchestratorsAreNamedSteps PROPERTIES LABELS unit)

# sacrwb installed and used from outside the checkout (docs/install.md): `cmake --install` to a
# prefix, the downstream example built against it with find_package(sacrwb), `pip install .`
# into a venv and a wheel, the Debian package's files and Depends (tests/install/install_test.sh).
if(SACRWB_PYTHON)
  add_test(NAME Install.PrefixDownstreamPipAndDebianPackage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${SACRWB_TEST_TMPDIR}install)
  set_tests_properties(Install.PrefixDownstreamPipAndDebianPackage PROPERTIES LABELS unit
                       ENVIRONMENT "CPACK=${CMAKE_CPACK_COMMAND}")
endif()
