# support/: libselfcal_support, files and formats over the library: the
# observation CSV (obsfile), CCSDS TDM (tdm), the leap-second file
# (leapfile), the preprocessing configuration read with inih (prepconf),
# force-model presets (models), the calibration report (report, HTML +
# JSON) and its JSON writer (jsonw), the preprocessing rounds' reporting
# (pipeline), two-line element sets (tle), CCSDS orbit messages (ndm),
# ILRS CPF predictions (cpf), the TDM's XML form through libxml2 (tdmxml).
# Depends on libselfcal, inih and libxml2.
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
file(GLOB SELFCAL_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(selfcal_support STATIC ${SELFCAL_SUPPORT_SOURCES})
target_include_directories(selfcal_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(selfcal_support PRIVATE ${SELFCAL_WARN})
target_link_libraries(selfcal_support PUBLIC selfcal_static PkgConfig::INIH PkgConfig::LIBXML2 m)
