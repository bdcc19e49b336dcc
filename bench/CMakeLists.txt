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
if(TARGET selfcal_io)
  add_executable(bench_io bench_io.c)
  target_compile_options(bench_io PRIVATE ${SELFCAL_WARN})
  target_link_libraries(bench_io PRIVATE selfcal_io selfcal_static m)
endif()
# the daemon's resources benchmark helpers (bench/daemon/run.sh): LD_PRELOAD
# shims, so not under the sanitizers
if(NOT SELFCAL_SANITIZE AND CMAKE_SYSTEM_NAME STREQUAL "Linux"
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
if(TARGET selfcal_tools)
  add_executable(bench_campaign bench_campaign.c)
  target_compile_options(bench_campaign PRIVATE ${SELFCAL_WARN})
  target_link_libraries(bench_campaign PRIVATE selfcal_tools selfcal_static m)
endif()
