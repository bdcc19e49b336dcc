# io/: the unit I/O library libselfcal_io (wire frames and their lexer,
# CRCs, ports behind one ops struct: POSIX fd/termios, libserialport,
# libmodbus TCP/RTU, capture-file replay; time tags; timing-unit driver;
# merge of angle and range streams; captures) and its tests that need
# special link options.  Protocols: docs/wire-protocols.md.  Depends on
# libselfcal only.
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)

file(GLOB SELFCAL_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io_*.c)
add_library(selfcal_io STATIC ${SELFCAL_IO_SOURCES})
target_include_directories(selfcal_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(selfcal_io PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcal_io PUBLIC selfcal_static PkgConfig::SERIALPORT PkgConfig::MODBUS m)

# Tests with link-time mocks (-Wl,--wrap): the libserialport port with its
# sp_* calls replaced, and the allocation count of the decoding chain.
function(selfcal_io_wrap_test name)
  set(opts "")
  foreach(s ${ARGN})
    list(APPEND opts "-Wl,--wrap=${s}")
  endforeach()
  add_executable(${name} tests/${name}.c ${CMAKE_SOURCE_DIR}/tests/testutil.c)
  target_compile_options(${name} PRIVATE ${SELFCAL_WARN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE selfcal_io PkgConfig::CMOCKA m)
  target_link_options(${name} PRIVATE ${opts})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests)
endfunction()

if(SELFCAL_BUILD_TESTS)
  # added before the top level enables testing: without this call the
  # add_test() lines below would be dropped
  enable_testing()
  pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_io_sp.c)
    selfcal_io_wrap_test(test_io_sp sp_get_port_by_name sp_open sp_close sp_free_port
      sp_set_baudrate sp_set_bits sp_set_parity sp_set_stopbits sp_set_flowcontrol
      sp_blocking_read_next sp_blocking_write sp_last_error_code sp_get_port_handle)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_io_alloc.c)
    selfcal_io_wrap_test(test_io_alloc malloc calloc realloc free)
  endif()
endif()

# captured-frame regressions: one test per capture, expected output checked
# in next to it (rebuild: test_io_regress --rebuild CAPTURE, review the diff)
if(SELFCAL_BUILD_TESTS)
  add_executable(test_io_regress tests/test_io_regress.c)
  target_compile_options(test_io_regress PRIVATE ${SELFCAL_WARN})
  target_link_libraries(test_io_regress PRIVATE selfcal_io)
  file(GLOB SELFCAL_IO_CAPTURES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/captures/*.cap)
  foreach(cap ${SELFCAL_IO_CAPTURES})
    get_filename_component(name ${cap} NAME_WE)
    add_test(NAME test_io_regress_${name} COMMAND test_io_regress ${cap})
  endforeach()
endif()
