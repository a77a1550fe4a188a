find_package(benchmark REQUIRED)
file(GLOB FES_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(fescycle-bench ${FES_BENCH_SOURCES})
target_link_libraries(fescycle-bench PRIVATE fescycle_engine fescycle_devices fes_warnings benchmark::benchmark_main)
