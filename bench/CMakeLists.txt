# Benchmarks: measured and charted, never asserted.
add_executable(ibl_bench_prefilter prefilter_bench.cpp)
target_link_libraries(ibl_bench_prefilter PRIVATE ibl_core)
find_package(benchmark REQUIRED)
add_executable(ibl_microbench microbench.cpp)
target_link_libraries(ibl_microbench PRIVATE ibl_core_internal benchmark::benchmark_main)
add_executable(ibl_bench_render render_bench.cpp)
target_link_libraries(ibl_bench_render PRIVATE ibl_core)
add_executable(ibl_bench_stability stability_bench.cpp)
target_link_libraries(ibl_bench_stability PRIVATE ibl_core_internal)
# The real error of the prefilter's maps against the stated one (dense probes).
add_executable(ibl_bench_accuracy accuracy_audit.cpp)
target_link_libraries(ibl_bench_accuracy PRIVATE ibl_core_internal TBB::tbb)
target_include_directories(ibl_bench_accuracy PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
# The split sum's error by n.v against the full GGX integral of the same map (docs/ggx.md).
add_executable(ibl_bench_splitsum splitsum_audit.cpp)
target_link_libraries(ibl_bench_splitsum PRIVATE ibl_core_internal TBB::tbb)
