cmake_minimum_required(VERSION 3.18)
project(selfcal VERSION 0.1.0 LANGUAGES C)

# selfcal: radar zero-value self-calibration from LEO satellite tracking.
# Build: cmake -S . -B build && cmake --build build && ctest --test-dir build

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SELFCAL_WERROR "Treat warnings as errors" OFF)
option(SELFCAL_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SELFCAL_TSAN "Build with -fsanitize=thread (scripts/tsan.sh)" OFF)
option(SELFCAL_BUILD_TESTS "Build the test suite" ON)
option(SELFCAL_BUILD_TOOLS "Build the command-line tools" ON)
# the network mode (support/netmsg, selfcal-netd): radars sharing passes
# through an MQTT broker; needs json-c and libmosquitto (pkg-config)
option(SELFCAL_BUILD_NET "Build the network messages and selfcal-netd (json-c, libmosquitto)" ON)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
# liberfa-dev ships erfa.pc
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)

set(SELFCAL_WARN -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wconversion -Wno-sign-conversion)
if(SELFCAL_WERROR)
  list(APPEND SELFCAL_WARN -Werror)
endif()
# -fsanitize=undefined leaves out float-cast-overflow with GCC: a double
# out of an integer type's range cast to it (a state file's 8.26e89) is
# undefined behaviour too, so it is asked for by name
if(SELFCAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(SELFCAL_TSAN)
  if(SELFCAL_SANITIZE)
    message(FATAL_ERROR "SELFCAL_TSAN and SELFCAL_SANITIZE exclude each other")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# --- the shipped gravity field, embedded into the library at build time ------
set(SELFCAL_GRAVITY_TXT ${CMAKE_CURRENT_SOURCE_DIR}/data/gravity/eigen-6s-40.txt)

# --- libselfcal ---------------------------------------------------------------
# selfcal/version.h from project(VERSION), into the build tree's include/
set(SELFCAL_GEN_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(include/selfcal/version.h.in ${SELFCAL_GEN_INCLUDE}/selfcal/version.h @ONLY)
file(GLOB SELFCAL_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.c)
add_library(selfcal_obj OBJECT ${SELFCAL_LIB_SOURCES})
target_include_directories(selfcal_obj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SELFCAL_GEN_INCLUDE}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lib ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_options(selfcal_obj PRIVATE ${SELFCAL_WARN})
# the library at -O3 in the optimised builds (the default RelWithDebInfo,
# and Release): bench_solve 10-13 % faster, and the same numbers bit for
# bit (ISO C allows no contraction, and there is no FMA without -march);
# a packager's own flags (build type None) are left as they are
option(SELFCAL_O3 "Compile libselfcal at -O3 in Release and RelWithDebInfo builds" ON)
if(SELFCAL_O3)
  target_compile_options(selfcal_obj PRIVATE
    $<$<OR:$<CONFIG:Release>,$<CONFIG:RelWithDebInfo>>:-O3>)
endif()
# only what the public headers declare (SC_BEGIN_DECLS, selfcal/api.h) is
# exported from libselfcal.so
set_target_properties(selfcal_obj PROPERTIES C_VISIBILITY_PRESET hidden)
target_link_libraries(selfcal_obj PUBLIC PkgConfig::GSL PkgConfig::ERFA)
include(cmake/EmbedGravity.cmake OPTIONAL RESULT_VARIABLE SELFCAL_EMBED)

add_library(selfcal SHARED $<TARGET_OBJECTS:selfcal_obj>)
add_library(selfcal_static STATIC $<TARGET_OBJECTS:selfcal_obj>)
set_target_properties(selfcal_static PROPERTIES OUTPUT_NAME selfcal)
set_target_properties(selfcal PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR})
foreach(t selfcal selfcal_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${SELFCAL_GEN_INCLUDE}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PUBLIC PkgConfig::GSL PkgConfig::ERFA m)
endforeach()
add_library(selfcal::selfcal ALIAS selfcal)
add_library(selfcal::selfcal_static ALIAS selfcal_static)

option(SELFCAL_BUILD_IO "Build libselfcal_io (io/: serial, Modbus, captures)" ON)
option(SELFCAL_BUILD_DAEMON "Build selfcald (daemon/; needs io/ and support/)" ON)
if(SELFCAL_BUILD_DAEMON AND NOT SELFCAL_BUILD_IO)
  message(FATAL_ERROR "SELFCAL_BUILD_DAEMON=ON needs SELFCAL_BUILD_IO=ON "
                      "(selfcald reads its units through libselfcal_io)")
endif()
find_package(Threads REQUIRED)

# install() rules without a COMPONENT (the programs of daemon/ and tools/)
# belong to the "tools" component, the selfcal package (cmake/Packaging.cmake)
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME tools)

# The layers, each a folder and a library; dependencies run one way
# (scripts/check-layers.sh checks the includes):
#   lib/ + include/selfcal/  libselfcal          <- GSL, ERFA
#   io/                      libselfcal_io       <- lib       (unit I/O)
#   support/                 libselfcal_support  <- lib       (files, formats)
#   daemon/                  selfcald            <- io, support, lib
#   tools/ (+ tools/common)  the programs        <- io, support, lib
if(SELFCAL_BUILD_IO)
  add_subdirectory(io)
endif()
if(SELFCAL_BUILD_DAEMON OR SELFCAL_BUILD_TOOLS OR SELFCAL_BUILD_TESTS)
  add_subdirectory(support)
endif()
if(SELFCAL_BUILD_DAEMON)
  add_subdirectory(daemon)
endif()
if(SELFCAL_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
add_subdirectory(bench)

# --- tests ------------------------------------------------------------------------
if(SELFCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # helpers of the daemon's live fault and kill tests (LD_PRELOAD clock
  # step, capture inspector)
  if(TARGET selfcald)
    add_subdirectory(tests/shim)
  endif()
endif()

# --- install ------------------------------------------------------------------------
# Components (one Debian package each, cmake/Packaging.cmake): lib (the
# shared library), dev (headers, static library, .so link, .pc, CMake
# package), tools (programs, man pages, systemd files, data).
install(DIRECTORY include/selfcal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT dev PATTERN "*.in" EXCLUDE)
install(FILES ${SELFCAL_GEN_INCLUDE}/selfcal/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/selfcal COMPONENT dev)
# shared library mode 0644 (not executable), as Debian wants
install(TARGETS selfcal selfcal_static EXPORT selfcalTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT lib NAMELINK_COMPONENT dev
          PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lib
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${SELFCAL_GRAVITY_TXT} DESTINATION ${CMAKE_INSTALL_DATADIR}/selfcal/gravity
        COMPONENT tools)
# man pages (man/): tools in section 1, the daemon's config in 5, the daemon
# in 8.  selfcald.8 names the installed example configuration under
# /usr/share/selfcal: the installed copy gets this install's data directory.
file(GLOB SELFCAL_MAN1 ${CMAKE_CURRENT_SOURCE_DIR}/man/*.1)
file(GLOB SELFCAL_MAN5 ${CMAKE_CURRENT_SOURCE_DIR}/man/*.5)
file(GLOB SELFCAL_MAN8 ${CMAKE_CURRENT_SOURCE_DIR}/man/*.8)
list(REMOVE_ITEM SELFCAL_MAN8 ${CMAKE_CURRENT_SOURCE_DIR}/man/selfcald.8)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS man/selfcald.8)
file(READ man/selfcald.8 SELFCAL_MAN_TEXT)
string(REPLACE "/usr/share/selfcal/" "${CMAKE_INSTALL_FULL_DATADIR}/selfcal/"
       SELFCAL_MAN_TEXT "${SELFCAL_MAN_TEXT}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/man/selfcald.8
     CONTENT "${SELFCAL_MAN_TEXT}" @ONLY)
install(FILES ${SELFCAL_MAN1} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT tools)
install(FILES ${SELFCAL_MAN5} DESTINATION ${CMAKE_INSTALL_MANDIR}/man5 COMPONENT tools)
install(FILES ${SELFCAL_MAN8} ${CMAKE_CURRENT_BINARY_DIR}/man/selfcald.8
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man8 COMPONENT tools)
# systemd unit (ExecStart= and --config from the install's sbindir and
# sysconfdir: conf/selfcald.service.in), sysusers and tmpfiles snippets, the
# example configurations (selfcald.8: FILES).  The unit goes to
# PREFIX/lib/systemd/system; the Debian package moves it to
# /lib/systemd/system (packaging/deb-stage.cmake).
configure_file(conf/selfcald.service.in ${CMAKE_CURRENT_BINARY_DIR}/conf/selfcald.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/conf/selfcald.service
        DESTINATION lib/systemd/system COMPONENT tools)
install(FILES conf/selfcal.sysusers DESTINATION lib/sysusers.d RENAME selfcal.conf
        COMPONENT tools)
install(FILES conf/selfcal.tmpfiles DESTINATION lib/tmpfiles.d RENAME selfcal.conf
        COMPONENT tools)
install(FILES conf/selfcald.conf.example conf/selfcal.conf.example
        DESTINATION ${CMAKE_INSTALL_DATADIR}/selfcal COMPONENT tools)
install(EXPORT selfcalTargets NAMESPACE selfcal::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/selfcal COMPONENT dev)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/selfcalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/selfcalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/selfcal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/selfcalConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/selfcalConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/selfcalConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/selfcal COMPONENT dev)
# relocatable .pc: prefix relative to the file itself, so that an install
# with `cmake --install --prefix DIR` is usable from DIR
file(RELATIVE_PATH SELFCAL_PC_TO_PREFIX
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(cmake/selfcal.pc.in ${CMAKE_CURRENT_BINARY_DIR}/selfcal.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/selfcal.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# --- packages: cpack -G DEB (docs/packaging.md) ------------------------------------
include(cmake/Packaging.cmake)
