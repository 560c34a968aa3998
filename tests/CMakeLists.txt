file(GLOB DFCONT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dfcont_tests ${DFCONT_TEST_SOURCES})
target_compile_options(dfcont_tests PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_tests PRIVATE dfcont GTest::gtest GTest::gtest_main)
target_compile_definitions(dfcont_tests PRIVATE DFCONT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  DFCONT_CLI="$<TARGET_FILE:dfcont_cli>")
include(GoogleTest)
# Labels instead of name lists in the scripts: "slow" (minutes under the sanitizers: Monte Carlo,
# sweeps, ramps, the wheelsets' harmonic balance to high H, the optimiser's 231-locus grid),
# "release" (meaningful uninstrumented only: every shipped case's plots and schemas), "fast" the
# rest. scripts/sanitize.sh runs -L fast.
set(DFCONT_SLOW_TESTS "*MonteCarlo*:Validation.*:Random.LyapunovAndFrequencyDomain*:Random.ContinuationInSpeed*:Readme.FreightCarRandom*:Random.AStartWithTheFrictionStuck*:Random.StuckFrictionBreaksAway*:Golden.RandomSigmas*:Design.OptimumIsTheBestPointOfAFineGrid*:HarmonicBalance.Section422Wheelset*:HarmonicBalance.WheelsetCriticalSpeed*")
set(DFCONT_RELEASE_TESTS "*Plots.AreFitForAReport*:Schemas.EveryKind*")
gtest_discover_tests(dfcont_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${DFCONT_SLOW_TESTS}:${DFCONT_RELEASE_TESTS}"
  PROPERTIES TIMEOUT 600 LABELS fast)
gtest_discover_tests(dfcont_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${DFCONT_SLOW_TESTS}" PROPERTIES TIMEOUT 600 LABELS slow)
gtest_discover_tests(dfcont_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${DFCONT_RELEASE_TESTS}" PROPERTIES TIMEOUT 600 LABELS release)

# The installed package works for another project (examples/consumer), against the CLI's answer.
add_test(NAME Install.ConsumerBuildsAgainstTheInstalledPackage
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<BOOL:${DFCONT_PYTHON}>)
set_tests_properties(Install.ConsumerBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600 LABELS release)

# The Python module: pytest suite (tests/python) on the build tree's package, against the CLI.
if(DFCONT_PYTHON)
  add_test(NAME Python.Module
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 900 LABELS fast
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DFCONT_CLI=$<TARGET_FILE:dfcont_cli>;DFCONT_SOURCE=${PROJECT_SOURCE_DIR}")
endif()

# Studies over MPI ranks (-DDFCONT_MPI=ON): 2 ranks give the threaded run's table.
if(DFCONT_MPI)
  add_test(NAME Study.MpiEqualsThreads
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_mpi.sh $<TARGET_FILE:dfcont_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data/study/study_small.ini)
  set_tests_properties(Study.MpiEqualsThreads PROPERTIES TIMEOUT 300 LABELS fast)
  add_test(NAME Study.MpiRefusedDirectoryEndsEveryRank
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_mpi_refused.sh $<TARGET_FILE:dfcont_cli>
            ${CMAKE_CURRENT_SOURCE_DIR}/data/study/study_small.ini ${PROJECT_SOURCE_DIR}/cases/wheelset_deadband.ini)
  set_tests_properties(Study.MpiRefusedDirectoryEndsEveryRank PROPERTIES TIMEOUT 300 LABELS fast)
endif()
