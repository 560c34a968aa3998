file(GLOB DFCONT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dfcont_bench ${DFCONT_BENCH_SOURCES})
target_compile_options(dfcont_bench PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_bench PRIVATE dfcont benchmark::benchmark benchmark::benchmark_main)
