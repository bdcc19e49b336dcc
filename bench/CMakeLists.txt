# bench/: benchmark programs (not tests).  Run: build/bench/bench_core
add_executable(bench_core bench_core.c)
target_compile_options(bench_core PRIVATE ${SELFCAL_WARN})
target_link_libraries(bench_core PRIVATE selfcal_static m)
