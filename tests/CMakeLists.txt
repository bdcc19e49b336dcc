# Every tests/test_*.c is one cmocka program and one CTest test; it runs
# with the working directory tests/ of the source tree so that data/ is
# found as "data/...".
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

file(GLOB SELFCAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${SELFCAL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  # a test goes with the layer it tests: test_io_* with libselfcal_io,
  # test_scd_* with the daemon, one that includes a tools/common header or
  # runs a tool program (tools/selfcal-*) with the tools
  file(STRINGS ${src} uses_tools REGEX
       "#include \"(cli|mc|multimc|multiscen|campscen|campmc|scenario|replay_multi)\\.h\"|tools/selfcal")
  if((name MATCHES "^test_io_" AND NOT TARGET selfcal_io) OR
     (name MATCHES "^test_scd_" AND NOT TARGET selfcald_core) OR
     (uses_tools AND NOT TARGET selfcal_tools))
    continue()
  endif()
  if(name MATCHES "^test_net" AND NOT SELFCAL_BUILD_NET)
    continue()   # the network messages need json-c (SELFCAL_BUILD_NET)
  endif()
  add_executable(${name} ${src} testutil.c)
  target_compile_options(${name} PRIVATE ${SELFCAL_WARN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_SOURCE_DIR}/lib)
  target_link_libraries(${name} PRIVATE selfcal_support selfcal_static PkgConfig::CMOCKA m)
  foreach(t selfcal_tools selfcal_io selfcald_core)
    if(TARGET ${t})
      target_link_libraries(${name} PRIVATE ${t})
    endif()
  endforeach()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    ENVIRONMENT "SELFCAL_SOURCE_DIR=${CMAKE_SOURCE_DIR};SELFCAL_BINARY_DIR=${CMAKE_BINARY_DIR}")
endforeach()

# shell-driven tests: tests/sh_*.sh, each one test; all but the install
# consumer and the layering check run the tools, the daemon's also selfcald
file(GLOB SELFCAL_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sh_*.sh)
foreach(src ${SELFCAL_SH_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if((NOT name MATCHES "^sh_(install_consumer|layers)$" AND NOT TARGET selfcal_tools) OR
     (name MATCHES "^sh_replay_capture" AND NOT TARGET selfcal_io) OR
     (name MATCHES "^sh_selfcald" AND NOT TARGET selfcald) OR
     (name MATCHES "^sh_campaign" AND NOT TARGET selfcal-campaign))
    continue()
  endif()
  if(name MATCHES "^sh_netd" AND NOT TARGET selfcal-netd)
    continue()   # selfcal-netd: SELFCAL_BUILD_NET
  endif()
  add_test(NAME ${name} COMMAND bash ${src})
  # exit 77: a test that cannot run here says so and is reported skipped
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    ENVIRONMENT "SELFCAL_SOURCE_DIR=${CMAKE_SOURCE_DIR};SELFCAL_BINARY_DIR=${CMAKE_BINARY_DIR};SELFCAL_SANITIZE=${SELFCAL_SANITIZE}")
endforeach()

# the convergence grid in full (about 2 minutes) in the plain build; under
# the sanitizers the seed's orbit from 40 N, east of the station (all
# elevations, both directions, every bias set), so the suite stays short
if(SELFCAL_SANITIZE AND TEST test_convergence_grid)
  set_property(TEST test_convergence_grid APPEND PROPERTY ENVIRONMENT "SELFCAL_GRID=reduced")
endif()
