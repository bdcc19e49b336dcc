# tools/: the command-line programs.  tools/common/ holds what only the
# tools use (option parsing, Monte Carlo drivers, scenarios, the
# multi-arc replay); files and formats are libselfcal_support's, unit I/O
# libselfcal_io's.
file(GLOB SELFCAL_TOOLS_COMMON CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.c)
# selfcal-netd (SELFCAL_BUILD_NET): the network solver and publisher over
# an MQTT broker, through libmosquitto
if(SELFCAL_BUILD_NET)
  pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
endif()
add_library(selfcal_tools STATIC ${SELFCAL_TOOLS_COMMON})
target_include_directories(selfcal_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_options(selfcal_tools PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcal_tools PUBLIC selfcal_support selfcal_static m)
# with libselfcal_io, selfcal-replay reads captures and selfcal-emu exists
if(TARGET selfcal_io)
  target_link_libraries(selfcal_tools PUBLIC selfcal_io)
  target_compile_definitions(selfcal_tools PUBLIC SELFCAL_HAVE_IO=1)
endif()

file(GLOB SELFCAL_TOOL_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/selfcal-*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/selfcalctl.c)
foreach(src ${SELFCAL_TOOL_MAINS})
  get_filename_component(name ${src} NAME_WE)
  if((name STREQUAL "selfcal-emu" OR name STREQUAL "selfcal-capture") AND NOT TARGET selfcal_io)
    continue()   # the unit emulator and the capture tool speak through libselfcal_io
  endif()
  if(name STREQUAL "selfcal-netd" AND NOT SELFCAL_BUILD_NET)
    continue()
  endif()
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${SELFCAL_WARN})
  target_link_libraries(${name} PRIVATE selfcal_tools selfcal_static m)
  if(name STREQUAL "selfcal-netd")
    target_link_libraries(${name} PRIVATE PkgConfig::MOSQUITTO)
  endif()
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
