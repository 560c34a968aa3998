file(GLOB DFCONT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dfcont_tests ${DFCONT_TEST_SOURCES})
target_compile_options(dfcont_tests PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_tests PRIVATE dfcont GTest::gtest GTest::gtest_main)
target_compile_definitions(dfcont_tests PRIVATE DFCONT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  DFCONT_CLI="$<TARGET_FILE:dfcont_cli>")
include(GoogleTest)
gtest_discover_tests(dfcont_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
