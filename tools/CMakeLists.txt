# tools: command-line fronts of the library.  tools/common/ holds the text
# I/O shared by the tools (observation CSV, leap-second file loading).
file(GLOB SELFCAL_TOOLS_COMMON CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.c)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
if(SELFCAL_TOOLS_COMMON)
  add_library(selfcal_tools STATIC ${SELFCAL_TOOLS_COMMON})
  target_include_directories(selfcal_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_compile_options(selfcal_tools PRIVATE ${SELFCAL_WARN})
  target_link_libraries(selfcal_tools PUBLIC selfcal_static PkgConfig::INIH)
  # the unit I/O library (daemon/io), when built, is available to the tools
  if(TARGET selfcal_io)
    target_link_libraries(selfcal_tools PUBLIC selfcal_io)
  endif()
endif()

file(GLOB SELFCAL_TOOL_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/selfcal-*.c)
foreach(src ${SELFCAL_TOOL_MAINS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${SELFCAL_WARN})
  target_link_libraries(${name} PRIVATE selfcal_tools selfcal_static m)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
