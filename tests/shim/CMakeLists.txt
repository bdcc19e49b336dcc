# tests/shim/: helpers of the daemon's live fault and kill tests
# (tests/sh_selfcald_fault_*.sh, tests/sh_selfcald_kill_live.sh).  Added by
# the top level, after daemon/ (selfcal_io), with
#   if(SELFCAL_BUILD_TESTS AND TARGET selfcal_io)
#     add_subdirectory(tests/shim)
#   endif()
# The tests find them in ${SELFCAL_BINARY_DIR}/tests/shim and build them
# with cc themselves when they are not there.
#
# sd_clockstep: LD_PRELOAD shim stepping CLOCK_REALTIME / gettimeofday /
# time by the seconds in $SHIM_CLOCK_FILE (the host clock jumping, for one
# process only).  Not built with the sanitizers: a preloaded library must
# not need the ASan runtime first in the link order.
add_library(sd_clockstep SHARED clockstep.c)
target_compile_options(sd_clockstep PRIVATE -std=gnu99 -Wall -Wextra -fno-sanitize=all)
target_link_options(sd_clockstep PRIVATE -fno-sanitize=all)
target_link_libraries(sd_clockstep PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
set_target_properties(sd_clockstep PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# capinfo: what a capture holds, through io_capture_to_obs (records,
# observations, torn tail, lexer counters), key=value lines; --csv: a time
# span of its observations as an observation CSV
add_executable(capinfo capinfo.c)
target_compile_options(capinfo PRIVATE ${SELFCAL_WARN})
target_link_libraries(capinfo PRIVATE selfcal_tools selfcal_io)
set_target_properties(capinfo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
