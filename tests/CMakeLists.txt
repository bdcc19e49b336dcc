# Every tests/test_*.c is one cmocka program and one CTest test; it runs
# with the working directory tests/ of the source tree so that data/ is
# found as "data/...".
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

file(GLOB SELFCAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${SELFCAL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  # without the daemon/ build (-DSELFCAL_BUILD_DAEMON=OFF) its tests go too
  if((name MATCHES "^test_io_" AND NOT TARGET selfcal_io) OR
     (name MATCHES "^test_sd_" AND NOT TARGET selfcald_core))
    continue()
  endif()
  add_executable(${name} ${src} testutil.c)
  target_compile_options(${name} PRIVATE ${SELFCAL_WARN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_SOURCE_DIR}/lib)
  target_link_libraries(${name} PRIVATE selfcal_static PkgConfig::CMOCKA m)
  if(TARGET selfcal_tools)
    target_link_libraries(${name} PRIVATE selfcal_tools)
  endif()
  # the daemon's unit tests link its core modules
  if(name MATCHES "^test_sd_" AND TARGET selfcald_core)
    target_link_libraries(${name} PRIVATE selfcald_core)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    ENVIRONMENT "SELFCAL_SOURCE_DIR=${CMAKE_SOURCE_DIR};SELFCAL_BINARY_DIR=${CMAKE_BINARY_DIR}")
endforeach()

# shell-driven tests (tools, install consumer): tests/*.sh, each one test
file(GLOB SELFCAL_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sh_*.sh)
foreach(src ${SELFCAL_SH_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if((name MATCHES "^sh_io|^sh_replay_capture" AND NOT TARGET selfcal_io) OR
     (name MATCHES "^sh_selfcald" AND NOT TARGET selfcald_core))
    continue()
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
