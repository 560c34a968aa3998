file(GLOB DFCONT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dfcont_bench ${DFCONT_BENCH_SOURCES})
target_compile_options(dfcont_bench PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_bench PRIVATE dfcont benchmark::benchmark benchmark::benchmark_main)

# One-run ratio harness (prints a table; no Google Benchmark timing loop).
add_executable(dfcont_bench_ratios ${CMAKE_CURRENT_SOURCE_DIR}/ratios/hunting_ratios.cpp)
target_compile_options(dfcont_bench_ratios PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_bench_ratios PRIVATE dfcont)
add_executable(dfcont_bench_forced ${CMAKE_CURRENT_SOURCE_DIR}/ratios/forced_ratios.cpp)
target_compile_options(dfcont_bench_forced PRIVATE ${DFCONT_WARNINGS} -Wno-conversion)
target_link_libraries(dfcont_bench_forced PRIVATE dfcont)
