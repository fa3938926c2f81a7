# Google Benchmark microbenchmarks (BOLDRAY_BUILD_BENCHMARKS=ON). Frame-rate benchmarks of whole
# scenes are `boldray bench`; these measure the pieces and their ceilings.
find_package(benchmark REQUIRED)
find_package(hwy REQUIRED)

add_executable(boldray_microbench load_benchmark.cpp gather_benchmark.cpp)
target_include_directories(boldray_microbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boldray_microbench PRIVATE boldray::io hwy::hwy benchmark::benchmark
                                                 benchmark::benchmark_main boldray::warnings)
