# Benchmarks: built with the project, run by hand or by the bench/*.sh scripts; never part of ctest.
add_executable(qlod_bench_store bench_store.cpp)
target_link_libraries(qlod_bench_store PRIVATE qlod)
add_executable(qlod_bench_read bench_read.cpp)
target_link_libraries(qlod_bench_read PRIVATE qlod)
add_executable(qlod_bench_hausdorff bench_hausdorff.cpp)
target_link_libraries(qlod_bench_hausdorff PRIVATE qlod)
# The QMS benchmarks of issue 3 (bench/run_qms.sh runs them); meshoptimizer is linked by these only.
find_package(meshoptimizer REQUIRED)
add_executable(qlod_bench_qms bench_qms.cpp)
target_link_libraries(qlod_bench_qms PRIVATE qlod qlod_warnings meshoptimizer::meshoptimizer)
add_executable(qlod_bench_scaling bench_scaling.cpp)
target_link_libraries(qlod_bench_scaling PRIVATE qlod qlod_warnings meshoptimizer::meshoptimizer)
# Quad remeshing and smoothing (issue 5): bench_remesh prints the README's "Remeshing" tables.
add_executable(qlod_bench_remesh bench_remesh.cpp)
target_link_libraries(qlod_bench_remesh PRIVATE qlod qlod_warnings meshoptimizer::meshoptimizer)
# Out-of-core ingest throughput against cat (issue 6).
add_executable(qlod_bench_ingest bench_ingest.cpp)
target_link_libraries(qlod_bench_ingest PRIVATE qlod qlod_warnings)
# In-core versus block (out-of-core) simplification (issue 6): bench_ooc blocks / incore / compare.
add_executable(qlod_bench_ooc bench_ooc.cpp)
target_link_libraries(qlod_bench_ooc PRIVATE qlod qlod_warnings)
# Draco chunk size of a streamed level: time, bytes and encoder memory (issue 6; cmd_build_ooc.cpp).
add_executable(qlod_bench_chunks bench_chunks.cpp)
target_link_libraries(qlod_bench_chunks PRIVATE qlod qlod_warnings meshoptimizer::meshoptimizer)
