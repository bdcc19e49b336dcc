# deb-post.cmake - CPack post-build script of the Debian packages
# (CPACK_POST_BUILD_SCRIPTS, set in cmake/Packaging.cmake).  CPack writes a
# postinst and a postrm that call ldconfig into a package with a shared
# library under /usr/lib; Debian wants the ldconfig trigger instead
# (packaging/libselfcal0/triggers, in the package already).  This takes the
# two scripts out of the library package again, if CPack wrote them, and
# builds the .deb anew from the same files.
if(NOT CPACK_GENERATOR STREQUAL "DEB")
  return()
endif()
find_program(SELFCAL_DPKG_DEB dpkg-deb REQUIRED)
foreach(deb IN LISTS CPACK_PACKAGE_FILES)
  get_filename_component(name "${deb}" NAME)
  if(NOT name MATCHES "^libselfcal[0-9]+_.*\\.deb$")
    continue()
  endif()
  set(tree "${CPACK_TOPLEVEL_DIRECTORY}/deb-post-tree")
  file(REMOVE_RECURSE "${tree}")
  execute_process(COMMAND "${SELFCAL_DPKG_DEB}" --raw-extract "${deb}" "${tree}"
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "deb-post.cmake: dpkg-deb --raw-extract ${deb} failed")
  endif()
  set(changed FALSE)
  foreach(script postinst postrm)
    set(f "${tree}/DEBIAN/${script}")
    if(EXISTS "${f}")
      file(READ "${f}" text)
      # only CPack's own script: "ldconfig" and nothing else
      string(REGEX REPLACE "#![^\n]*\n|set -e|if \\[ \"\\$1\" = \"[a-z]+\" \\]; then|ldconfig|fi|[ \t\n]" "" rest "${text}")
      if(rest STREQUAL "")
        file(REMOVE "${f}")
        set(changed TRUE)
      endif()
    endif()
  endforeach()
  if(changed)
    execute_process(COMMAND "${SELFCAL_DPKG_DEB}" --root-owner-group -Zxz --build "${tree}" "${deb}"
                    OUTPUT_QUIET RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "deb-post.cmake: dpkg-deb --build ${deb} failed")
    endif()
  endif()
  file(REMOVE_RECURSE "${tree}")
endforeach()
