# bench/daemon: helpers of the daemon's resources benchmark (run.sh,
# docs/resources.md).  run.sh builds them itself with cc when the build tree
# does not have them.  Added by bench/CMakeLists.txt:
#   if(NOT SELFCAL_SANITIZE AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
#     add_subdirectory(daemon)
#   endif()
# (not under the sanitizers: an LD_PRELOAD allocator shim built with ASan
# would fight ASan's own allocator).
add_library(malloc_count MODULE ${CMAKE_CURRENT_SOURCE_DIR}/../malloc_count.c)
target_compile_options(malloc_count PRIVATE ${SELFCAL_WARN})
target_link_libraries(malloc_count PRIVATE ${CMAKE_DL_LIBS})

add_library(handoff_trace MODULE handoff_trace.c)
target_compile_options(handoff_trace PRIVATE ${SELFCAL_WARN})
target_link_libraries(handoff_trace PRIVATE ${CMAKE_DL_LIBS})

add_executable(selfcald-tstamp tstamp.c)
target_compile_options(selfcald-tstamp PRIVATE ${SELFCAL_WARN})
