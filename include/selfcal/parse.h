/*
 * selfcal/parse.h - the one way numbers are read from text by the project's
 * readers (observation files, INI configurations, state files, command
 * lines): decimal notation only.
 *
 * strtod alone also takes C99 hexadecimal ("0x1p3"), "inf", "nan" and
 * locale-dependent forms; a radar's files and configurations never
 * legitimately hold them, and "lat_deg = 0x28" read as 40 is an error that
 * must be said, not taken.  Prefix sc_parse_.
 */
#ifndef SELFCAL_PARSE_H
#define SELFCAL_PARSE_H

#include "selfcal/api.h"

SC_BEGIN_DECLS

/*
 * sc_parse_decimal - the decimal number at the start of s:
 * [+-] digits [. digits] [(e|E) [+-] digits], at least one digit before
 * the exponent (".5" and "5." are numbers, "." and "e5" are not).
 *
 * Given:    s     text (not NULL)
 * Returned: *x    the number, correctly rounded (strtod on the same
 *                 characters; C locale decimal point '.')
 *           *end  (if end not NULL) the first character after it
 * Status:   SC_OK; SC_EPARSE no decimal number at s (*x untouched, *end =
 *           s); SC_EDOMAIN a decimal number whose value overflows a double
 *           (*x untouched, *end after it).  Underflow to zero or to a
 *           subnormal is SC_OK.
 * Whether the rest of the text may follow is the caller's rule
 * (sc_parse_decimal_all for a whole field).
 */
int sc_parse_decimal(const char *s, const char **end, double *x);

/*
 * sc_parse_decimal_all - s is one decimal number, optionally surrounded by
 * blanks (space, tab) and nothing else; status as sc_parse_decimal, and
 * SC_EPARSE when anything else follows.
 */
int sc_parse_decimal_all(const char *s, double *x);

SC_END_DECLS

#endif
