# daemon/: selfcald, the unattended daemon.  selfcald_core is every
# daemon/scd_*.c except main, so that the cmocka tests tests/test_scd_*.c
# can link the modules they test.  Depends on libselfcal_io,
# libselfcal_support and libselfcal; optional libsystemd (sd_notify);
# with SELFCAL_BUILD_NET, libmosquitto (scd_net: the network mode; json-c
# comes with libselfcal_support, which defines SELFCAL_HAVE_NET).
pkg_check_modules(SYSTEMD IMPORTED_TARGET libsystemd)

file(GLOB SELFCALD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scd_*.c)
add_library(selfcald_core STATIC ${SELFCALD_CORE_SOURCES})
target_include_directories(selfcald_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(selfcald_core PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcald_core PUBLIC selfcal_io selfcal_support selfcal_static
                      Threads::Threads m)
target_compile_definitions(selfcald_core PUBLIC SELFCAL_HAVE_IO=1
  "SCD_CONF_DEFAULT_PATH=\"${CMAKE_INSTALL_FULL_SYSCONFDIR}/selfcal/selfcald.conf\""
  "SCD_CONF_EXAMPLE_PATH=\"${CMAKE_INSTALL_FULL_DATADIR}/selfcal/selfcald.conf.example\"")
if(SELFCAL_BUILD_NET)
  pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
  target_link_libraries(selfcald_core PUBLIC PkgConfig::MOSQUITTO)
endif()
if(SYSTEMD_FOUND)
  target_link_libraries(selfcald_core PUBLIC PkgConfig::SYSTEMD)
  target_compile_definitions(selfcald_core PRIVATE SELFCAL_HAVE_SYSTEMD=1)
endif()

add_executable(selfcald selfcald.c)
target_compile_options(selfcald PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcald PRIVATE selfcald_core)
install(TARGETS selfcald RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
