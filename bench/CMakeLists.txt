# bench/: benchmark programs (not tests).  Run: build/bench/bench_core,
# build/bench/bench_solve
add_executable(bench_core bench_core.c)
target_compile_options(bench_core PRIVATE ${SELFCAL_WARN})
target_link_libraries(bench_core PRIVATE selfcal_static m)
if(TARGET selfcal_tools)
  add_executable(bench_solve bench_solve.c)
  target_compile_options(bench_solve PRIVATE ${SELFCAL_WARN})
  target_link_libraries(bench_solve PRIVATE selfcal_tools selfcal_static m)
  add_executable(bench_prep bench_prep.c)
  target_compile_options(bench_prep PRIVATE ${SELFCAL_WARN})
  target_link_libraries(bench_prep PRIVATE selfcal_tools selfcal_static m)
endif()
