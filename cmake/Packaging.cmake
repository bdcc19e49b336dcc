# Packaging.cmake - CPack settings: three Debian packages, one per install
# component (CMakeLists.txt), built with `cpack -G DEB` in a build tree
# configured with -DCMAKE_INSTALL_PREFIX=/usr (scripts/check-deb.sh does it
# and checks the result; docs/packaging.md).
#
#   component  package          contents
#   lib        libselfcal0      libselfcal.so.0 (the SONAME: SOVERSION =
#                               PROJECT_VERSION_MAJOR)
#   dev        libselfcal-dev   headers, libselfcal.a, libselfcal.so, .pc,
#                               CMake package
#   tools      selfcal          selfcald and the tools, manual pages, the
#                               systemd unit, sysusers.d and tmpfiles.d
#                               snippets, example configurations, gravity
#
# Debian files (copyright, changelog.Debian.gz, README.Debian) are install
# rules EXCLUDE_FROM_ALL: only a component install (cpack, or
# `cmake --install --component`) has them.  packaging/deb-stage.cmake moves
# the unit to /lib/systemd/system and gzips the manual pages in the staging
# tree.  Maintainer scripts: packaging/selfcal/ (they enable and start
# nothing).

set(SELFCAL_DEB_RELEASE 1)
set(SELFCAL_DEB_VERSION ${PROJECT_VERSION}-${SELFCAL_DEB_RELEASE})
set(SELFCAL_LIB_PACKAGE libselfcal${PROJECT_VERSION_MAJOR})
set(SELFCAL_DEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/packaging)

# --- Debian documentation files of each package ----------------------------------
# changelog.Debian.gz: gzip -9n (no file name, no time stamp: reproducible)
find_program(SELFCAL_GZIP gzip)
set(SELFCAL_DEB_CHANGELOG ${CMAKE_CURRENT_BINARY_DIR}/packaging/changelog.Debian.gz)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SELFCAL_DEB_DIR}/changelog)
if(SELFCAL_GZIP)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/packaging)
  execute_process(COMMAND ${SELFCAL_GZIP} -9nc ${SELFCAL_DEB_DIR}/changelog
                  OUTPUT_FILE ${SELFCAL_DEB_CHANGELOG} RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "gzip of packaging/changelog failed")
  endif()
  foreach(_pair "lib;${SELFCAL_LIB_PACKAGE}" "dev;libselfcal-dev" "tools;selfcal")
    list(GET _pair 0 _comp)
    list(GET _pair 1 _pkg)
    install(FILES ${SELFCAL_DEB_DIR}/copyright ${SELFCAL_DEB_CHANGELOG}
            DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_pkg}
            COMPONENT ${_comp} EXCLUDE_FROM_ALL)
  endforeach()
  install(FILES ${SELFCAL_DEB_DIR}/README.Debian
          DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/selfcal
          COMPONENT tools EXCLUDE_FROM_ALL)
endif()

# --- CPack --------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME selfcal)
set(CPACK_PACKAGE_VENDOR "selfcal maintainers")
set(CPACK_PACKAGE_CONTACT
    "selfcal maintainers <maintainers@users.noreply.selfcal.example>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# no CPACK_PACKAGE_DESCRIPTION_SUMMARY: each package's synopsis is the
# first line of its CPACK_DEBIAN_<COMPONENT>_DESCRIPTION
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_PRE_BUILD_SCRIPTS ${SELFCAL_DEB_DIR}/deb-stage.cmake)
set(CPACK_POST_BUILD_SCRIPTS ${SELFCAL_DEB_DIR}/deb-post.cmake)
set(CPACK_COMPONENTS_ALL lib dev tools)
set(CPACK_DEB_COMPONENT_INSTALL ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)   # NAME_VERSION-RELEASE_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE ${SELFCAL_DEB_RELEASE})
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# shlibs for every package with a shared library (libselfcal0 only):
# "libselfcal 0 libselfcal0 (>= 0.1.0-1)"
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)

# lib: the shared library, with shlibs and the ldconfig trigger (CPack's
# ldconfig postinst and postrm are taken out by packaging/deb-post.cmake)
set(CPACK_DEBIAN_LIB_PACKAGE_NAME ${SELFCAL_LIB_PACKAGE})
set(CPACK_DEBIAN_LIB_PACKAGE_SECTION libs)
set(CPACK_DEBIAN_LIB_PACKAGE_CONTROL_EXTRA ${SELFCAL_DEB_DIR}/libselfcal0/triggers)
set(CPACK_DEBIAN_LIB_DESCRIPTION
"radar zero-value self-calibration library
libselfcal estimates the range, azimuth and elevation zero values of a
ground tracking radar from its tracking of LEO satellites: preprocessing
(unwrap, refraction, editing, normal points), orbit propagation with the
EIGEN-6S gravity field compiled in, and the bias solve of one or several
passes.
.
This package contains the shared library.")

# dev: headers, static library, pkg-config and CMake files
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libselfcal-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_ARCHITECTURE_DEPENDS ON)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "${SELFCAL_LIB_PACKAGE} (= ${SELFCAL_DEB_VERSION}), libgsl-dev, liberfa-dev, pkgconf | pkg-config")
set(CPACK_DEBIAN_DEV_DESCRIPTION
"radar zero-value self-calibration library - development files
libselfcal estimates the range, azimuth and elevation zero values of a
ground tracking radar from its tracking of LEO satellites.
.
This package contains the headers, the static library, selfcal.pc for
pkg-config and the CMake package (find_package(selfcal), target
selfcal::selfcal).")

# tools: the daemon and the programs (linked with the static library:
# dpkg-shlibdeps finds GSL, ERFA and the I/O libraries, not libselfcal0);
# tzdata for leap-seconds.list
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME selfcal)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION science)
set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS "tzdata")
set(CPACK_DEBIAN_TOOLS_PACKAGE_CONTROL_EXTRA
    ${SELFCAL_DEB_DIR}/selfcal/postinst
    ${SELFCAL_DEB_DIR}/selfcal/prerm
    ${SELFCAL_DEB_DIR}/selfcal/postrm)
set(CPACK_DEBIAN_TOOLS_DESCRIPTION
"radar zero-value self-calibration daemon and tools
selfcal calibrates the range, azimuth and elevation zero values of a
ground tracking radar from its tracking of LEO satellites.
.
selfcald runs on the radar control computer as a systemd service: it
reads the servo, ranging and timing units (serial or Modbus), detects
passes, estimates the biases after each pass, fuses them and writes
corrections back only as its policy allows.  selfcalctl talks to it.
selfcal-replay, selfcal-sim, selfcal-mc, selfcal-campaign and the other
tools replay, simulate and analyse passes.
.
The package creates the system user selfcal and /var/lib/selfcal; it
enables and starts nothing.")

include(CPack)
