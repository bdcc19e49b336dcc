# support/: libselfcal_support, files and formats over the library: the
# observation CSV (obsfile), CCSDS TDM (tdm), the leap-second file
# (leapfile), the preprocessing configuration read with inih (prepconf),
# force-model presets (models), the calibration report (report, HTML +
# JSON) and its JSON writer (jsonw), the preprocessing rounds' reporting
# (pipeline), two-line element sets (tle), CCSDS orbit messages (ndm),
# ILRS CPF predictions (cpf), the TDM's XML form through libxml2 (tdmxml),
# the network messages through json-c (netmsg) and their idempotent store
# (netstore).  Depends on libselfcal, inih, libxml2 and json-c.
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
file(GLOB SELFCAL_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
# the network messages (netmsg, netstore) only with SELFCAL_BUILD_NET (json-c)
if(SELFCAL_BUILD_NET)
  pkg_check_modules(JSONC REQUIRED IMPORTED_TARGET json-c)
else()
  list(FILTER SELFCAL_SUPPORT_SOURCES EXCLUDE REGEX "/net[a-z]*\\.c$")
endif()
add_library(selfcal_support STATIC ${SELFCAL_SUPPORT_SOURCES})
target_include_directories(selfcal_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(selfcal_support PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcal_support PUBLIC selfcal_static PkgConfig::INIH PkgConfig::LIBXML2 m)
if(SELFCAL_BUILD_NET)
  target_link_libraries(selfcal_support PUBLIC PkgConfig::JSONC)
  target_compile_definitions(selfcal_support PUBLIC SELFCAL_HAVE_NET=1)
endif()
