# tests/shim/: helpers of the daemon's live fault and kill tests
# (tests/sh_selfcald_fault_*.sh, tests/sh_selfcald_kill_live.sh).  Added by
# the top level when the daemon is built.  The tests find them in ${SELFCAL_BINARY_DIR}/tests/shim and build them
# with cc themselves when they are not there.
#
# scd_clockstep: LD_PRELOAD shim stepping CLOCK_REALTIME / gettimeofday /
# time by the seconds in $SHIM_CLOCK_FILE (the host clock jumping, for one
# process only).  Not built with the sanitizers: a preloaded library must
# not need the ASan runtime first in the link order.
add_library(scd_clockstep SHARED clockstep.c)
target_compile_options(scd_clockstep PRIVATE -std=gnu99 -Wall -Wextra -fno-sanitize=all)
target_link_options(scd_clockstep PRIVATE -fno-sanitize=all)
target_link_libraries(scd_clockstep PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
set_target_properties(scd_clockstep PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# capinfo: what a capture holds, through io_capture_to_obs (records,
# observations, torn tail, lexer counters), key=value lines; --csv: a time
# span of its observations as an observation CSV
add_executable(capinfo capinfo.c)
target_compile_options(capinfo PRIVATE ${SELFCAL_WARN})
target_link_libraries(capinfo PRIVATE selfcal_support selfcal_io)
set_target_properties(capinfo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# capmake: a capture made from an observation CSV (one framed unit, an
# ANGLES and a RANGE frame per observation), for sh_capture_tool
add_executable(capmake capmake.c)
target_compile_options(capmake PRIVATE ${SELFCAL_WARN})
target_link_libraries(capmake PRIVATE selfcal_support selfcal_io)
set_target_properties(capmake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
