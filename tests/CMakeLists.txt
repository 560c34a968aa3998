file(GLOB DFCONT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dfcont_tests ${DFCONT_TEST_SOURCES})
target_compile_options(dfcont_tests PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_tests PRIVATE dfcont GTest::gtest GTest::gtest_main)
target_compile_definitions(dfcont_tests PRIVATE DFCONT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  DFCONT_CLI="$<TARGET_FILE:dfcont_cli>")
include(GoogleTest)
gtest_discover_tests(dfcont_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The installed package works for another project (examples/consumer), against the CLI's answer.
add_test(NAME Install.ConsumerBuildsAgainstTheInstalledPackage
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.ConsumerBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600)
