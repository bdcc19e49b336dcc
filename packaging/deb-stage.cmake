# deb-stage.cmake - CPack pre-build script of the Debian packages
# (CPACK_PRE_BUILD_SCRIPTS, set in cmake/Packaging.cmake).  Runs on the
# staged files of every component before the .deb files are made:
#  * the systemd unit moves from /usr/lib/systemd/system to
#    /lib/systemd/system, where Debian 12 keeps units (systemd.pc's
#    systemdsystemunitdir); the install rules put it under the prefix so
#    that `cmake --install --prefix DIR` never writes outside DIR;
#  * manual pages are compressed with gzip -9n (no name, no time stamp);
#  * ELF files lose their .comment and .note sections and static libraries
#    their debugging symbols, as dh_strip does (CPACK_STRIP_FILES has
#    already run strip on the programs and the shared library).
if(NOT CPACK_TEMPORARY_DIRECTORY)
  message(FATAL_ERROR "deb-stage.cmake: run by cpack only")
endif()
if(NOT CPACK_GENERATOR STREQUAL "DEB")
  return()   # another generator (cpack -G TGZ ...): the files as installed
endif()
if(NOT CPACK_PACKAGING_INSTALL_PREFIX STREQUAL "/usr")
  message(WARNING "deb-stage.cmake: the packages install under "
          "${CPACK_PACKAGING_INSTALL_PREFIX}, not /usr: configure the build "
          "with -DCMAKE_INSTALL_PREFIX=/usr for Debian packages")
endif()
find_program(SELFCAL_GZIP gzip REQUIRED)
find_program(SELFCAL_STRIP strip REQUIRED)
file(GLOB comps LIST_DIRECTORIES true "${CPACK_TEMPORARY_DIRECTORY}/*")
if(NOT CPACK_DEB_COMPONENT_INSTALL)
  set(comps "${CPACK_TEMPORARY_DIRECTORY}")
endif()
set(prefix "${CPACK_PACKAGING_INSTALL_PREFIX}")
foreach(c IN LISTS comps)
  if(NOT IS_DIRECTORY "${c}")
    continue()
  endif()
  if(IS_DIRECTORY "${c}${prefix}/lib/systemd/system" AND NOT prefix STREQUAL "")
    file(MAKE_DIRECTORY "${c}/lib/systemd")
    file(RENAME "${c}${prefix}/lib/systemd/system" "${c}/lib/systemd/system")
    file(GLOB left "${c}${prefix}/lib/systemd/*")
    if(NOT left)
      file(REMOVE_RECURSE "${c}${prefix}/lib/systemd")
    endif()
  endif()
  file(GLOB_RECURSE files LIST_DIRECTORIES false "${c}/*")
  foreach(f IN LISTS files)
    if(IS_SYMLINK "${f}")
      continue()
    endif()
    set(args)
    if(f MATCHES "\\.a$")
      set(args --strip-debug --enable-deterministic-archives)
    else()
      file(READ "${f}" magic LIMIT 4 HEX)
      if(magic STREQUAL "7f454c46")
        set(args --strip-unneeded)
      endif()
    endif()
    if(args)
      execute_process(COMMAND "${SELFCAL_STRIP}" ${args} --remove-section=.comment
                              --remove-section=.note "${f}" RESULT_VARIABLE rc)
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR "deb-stage.cmake: strip ${f} failed")
      endif()
    endif()
  endforeach()
  file(GLOB_RECURSE pages "${c}${prefix}/share/man/*")
  foreach(p IN LISTS pages)
    if(p MATCHES "/man[1-9]/[^/]+\\.[1-9]$" AND NOT IS_SYMLINK "${p}")
      execute_process(COMMAND "${SELFCAL_GZIP}" -9nf "${p}" RESULT_VARIABLE rc)
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR "deb-stage.cmake: gzip ${p} failed")
      endif()
    endif()
  endforeach()
endforeach()
