# daemon/selfcald.cmake - selfcald (the unattended daemon, issue 7) and
# selfcalctl.  Included by the top-level CMakeLists.txt after tools/ and
# daemon/ (the unit I/O library selfcal_io) are processed.
#
# selfcald_core: every daemon/sd_*.c except main, so that the cmocka tests
# tests/test_sd_*.c can link the modules they test.
find_package(Threads REQUIRED)
pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)

file(GLOB SELFCALD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/sd_*.c)
add_library(selfcald_core STATIC ${SELFCALD_CORE_SOURCES})
target_include_directories(selfcald_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
target_compile_options(selfcald_core PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcald_core PUBLIC selfcal_tools selfcal_static Threads::Threads m)
if(TARGET selfcal_io)
  target_link_libraries(selfcald_core PUBLIC selfcal_io)
  target_compile_definitions(selfcald_core PUBLIC SELFCAL_HAVE_IO=1)
endif()
if(SYSTEMD_FOUND)
  target_link_libraries(selfcald_core PUBLIC PkgConfig::SYSTEMD)
  target_compile_definitions(selfcald_core PRIVATE SELFCAL_HAVE_SYSTEMD=1)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/selfcald.c)
  add_executable(selfcald ${CMAKE_CURRENT_SOURCE_DIR}/daemon/selfcald.c)
  target_compile_options(selfcald PRIVATE ${SELFCAL_WARN})
  target_link_libraries(selfcald PRIVATE selfcald_core)
  install(TARGETS selfcald RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/selfcalctl.c)
  add_executable(selfcalctl ${CMAKE_CURRENT_SOURCE_DIR}/tools/selfcalctl.c)
  target_compile_options(selfcalctl PRIVATE ${SELFCAL_WARN})
  target_link_libraries(selfcalctl PRIVATE selfcal_tools)
  install(TARGETS selfcalctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
