# EmbedGravity.cmake - compile the shipped EIGEN-6S field (with its
# time-variable terms, as ICGEM data lines) into libselfcal.
#
# Two roles in one file:
#  * included from CMakeLists.txt (project mode, after selfcal_obj exists):
#    adds a build-time rule that turns ${SELFCAL_GRAVITY_TXT} into
#    generated/sc_eigen6s_data.c and adds that source to selfcal_obj.  The
#    rule depends on the text and on this file, so editing either
#    regenerates the table on the next build.
#  * run as a script (cmake -DIN=<txt> -DOUT=<c> -P EmbedGravity.cmake):
#    does the conversion.
#
# The table has one row per data line of the text, in its order, and keeps
# every number exactly as written (the C compiler rounds the decimal string
# as strtod does in sc_gravity_field_parse); lib/gravity.c evaluates rows
# and parsed lines with the same code, so the embedded copy and a parse of
# the text give bit-identical coefficients at any epoch (checked in
# tests/test_force.c and tests/test_gravity_tv.c).
# The rule also depends on lib/gravity_rows.h, the row layout.

if(CMAKE_SCRIPT_MODE_FILE)
  # --- script mode: text -> C source -------------------------------------
  if(NOT IN OR NOT OUT)
    message(FATAL_ERROR "EmbedGravity: usage cmake -DIN=<txt> -DOUT=<c> -P EmbedGravity.cmake")
  endif()
  # one list element per line, blank lines kept so that line numbers hold;
  # ';' and brackets (list syntax) can only occur in comments: neutralised
  file(READ "${IN}" text)
  string(REPLACE "\r" "" text "${text}")
  string(REGEX REPLACE "[][;]" "_" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(num "[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eEdD][-+]?[0-9]+)?")
  # row keys, as lib/gravity_rows.h
  set(key_gfc 0)
  set(key_gfct 1)
  set(key_trnd 2)
  set(key_dot 2)
  set(key_acos 3)
  set(key_asin 4)
  set(rows "")
  set(count 0)
  set(maxn 0)
  set(lineno 0)
  set(gm "")
  set(re "")
  foreach(line IN LISTS lines)
    math(EXPR lineno "${lineno} + 1")
    set(key "")
    if(line MATCHES "^[ \t]*#")
      if(line MATCHES "earth_gravity_constant[ \t]+(${num})")
        set(gm "${CMAKE_MATCH_1}")
      endif()
      if(line MATCHES "radius[ \t]+(${num})")
        set(re "${CMAKE_MATCH_1}")
      endif()
    elseif(line MATCHES "^[ \t]*$")
      # blank line
    elseif(line MATCHES "^[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+(${num})[ \t]+(${num})[ \t]*$")
      # n m C S
      set(key gfc)
      set(n "${CMAKE_MATCH_1}")
      set(m "${CMAKE_MATCH_2}")
      set(c "${CMAKE_MATCH_3}")
      set(s "${CMAKE_MATCH_6}")
      set(extra "")
    elseif(line MATCHES "^[ \t]*(gfc|gfct|trnd|dot|acos|asin)[ \t]+([0-9]+)[ \t]+([0-9]+)[ \t]+(.*)$")
      # ICGEM: key L M C S [sC sS] [t0 | period]
      set(key "${CMAKE_MATCH_1}")
      set(n "${CMAKE_MATCH_2}")
      set(m "${CMAKE_MATCH_3}")
      string(STRIP "${CMAKE_MATCH_4}" extra)
      string(REGEX REPLACE "[ \t]+" ";" extra "${extra}")
      list(LENGTH extra nx)
      if(nx LESS 2)
        message(FATAL_ERROR "${IN}:${lineno}: ${key} without C and S")
      endif()
      list(GET extra 0 c)
      list(GET extra 1 s)
      list(REMOVE_AT extra 0 1)
      if(NOT c MATCHES "^${num}$" OR NOT s MATCHES "^${num}$")
        message(FATAL_ERROR "${IN}:${lineno}: C or S is not a number: ${line}")
      endif()
    else()
      message(FATAL_ERROR "${IN}:${lineno}: neither 'n m C S' nor an ICGEM data line: ${line}")
    endif()
    if(NOT key STREQUAL "")
      list(LENGTH extra nx)
      set(arg 0)
      set(sod 0)
      if(key MATCHES "^(gfct|acos|asin)$")
        if(NOT (nx EQUAL 1 OR nx EQUAL 3))
          message(FATAL_ERROR "${IN}:${lineno}: ${key} needs [sigma_C sigma_S] and its t0 or period")
        endif()
        list(GET extra -1 last)
        if(key STREQUAL "gfct")
          # t0 yyyymmdd (12:00 TT) or yyyymmdd.hhmm, as lib/gravity.c reads it
          if(last MATCHES "^([0-9][0-9][0-9][0-9][0-9][0-9][0-9][0-9])$")
            set(arg "${CMAKE_MATCH_1}")
            set(sod 43200)
          elseif(last MATCHES "^([0-9][0-9][0-9][0-9][0-9][0-9][0-9][0-9])\\.([0-9][0-9])([0-9][0-9])$")
            set(arg "${CMAKE_MATCH_1}")
            math(EXPR sod "1${CMAKE_MATCH_2} * 3600 - 360000 + 1${CMAKE_MATCH_3} * 60 - 6000")
          else()
            message(FATAL_ERROR "${IN}:${lineno}: t0 '${last}' is not yyyymmdd[.hhmm]")
          endif()
        else()
          if(NOT last MATCHES "^${num}$")
            message(FATAL_ERROR "${IN}:${lineno}: period '${last}' is not a number")
          endif()
          string(REGEX REPLACE "[dD]" "e" arg "${last}")
        endif()
      elseif(NOT (nx EQUAL 0 OR nx EQUAL 2))
        message(FATAL_ERROR "${IN}:${lineno}: ${key} has ${nx} fields after C S")
      endif()
      string(REGEX REPLACE "[dD]" "e" c "${c}")
      string(REGEX REPLACE "[dD]" "e" s "${s}")
      if(m GREATER n)
        message(FATAL_ERROR "${IN}:${lineno}: order ${m} > degree ${n}")
      endif()
      if(n LESS_EQUAL 40)
        string(APPEND rows "    {${key_${key}}, ${n}, ${m}, ${sod}, ${arg}, ${c}, ${s}},\n")
        math(EXPR count "${count} + 1")
        if(n GREATER maxn)
          set(maxn ${n})
        endif()
      endif()
    endif()
  endforeach()
  if(gm STREQUAL "" OR re STREQUAL "")
    message(FATAL_ERROR "${IN}: no 'earth_gravity_constant X' / 'radius Y' in the header")
  endif()
  if(count EQUAL 0)
    message(FATAL_ERROR "${IN}: no coefficients")
  endif()
  get_filename_component(src_name "${IN}" NAME)
  set(body "/* Generated by cmake/EmbedGravity.cmake from ${src_name}: do not edit.\n")
  string(APPEND body " * One row per data line, in the text's order: key, n, m, second of the\n")
  string(APPEND body " * day of t0, t0 date or period, C, S (fully normalised); GM in m^3/s^2,\n")
  string(APPEND body " * radius in m. */\n")
  string(APPEND body "#include \"gravity_rows.h\"\n\n")
  string(APPEND body "extern const sc_gravity_row sc_eigen6s_rows[${count}];\n")
  string(APPEND body "extern const int sc_eigen6s_count, sc_eigen6s_nmax;\n")
  string(APPEND body "extern const double sc_eigen6s_gm_m3_s2, sc_eigen6s_re_m;\n\n")
  string(APPEND body "const int sc_eigen6s_count = ${count}, sc_eigen6s_nmax = ${maxn};\n")
  string(APPEND body "const double sc_eigen6s_gm_m3_s2 = ${gm}, sc_eigen6s_re_m = ${re};\n")
  string(APPEND body "const sc_gravity_row sc_eigen6s_rows[${count}] = {\n${rows}};\n")
  # write through a temporary so that an interrupted run leaves no half file
  file(WRITE "${OUT}.tmp" "${body}")
  file(RENAME "${OUT}.tmp" "${OUT}")
  return()
endif()

# --- project mode: the build rule ------------------------------------------
set(SELFCAL_EIGEN6S_C ${CMAKE_CURRENT_BINARY_DIR}/generated/sc_eigen6s_data.c)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${SELFCAL_EIGEN6S_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${SELFCAL_GRAVITY_TXT} -DOUT=${SELFCAL_EIGEN6S_C}
          -P ${CMAKE_CURRENT_LIST_FILE}
  DEPENDS ${SELFCAL_GRAVITY_TXT} ${CMAKE_CURRENT_LIST_FILE}
          ${CMAKE_CURRENT_SOURCE_DIR}/lib/gravity_rows.h
  COMMENT "Embedding the EIGEN-6S gravity field"
  VERBATIM)
target_sources(selfcal_obj PRIVATE ${SELFCAL_EIGEN6S_C})
