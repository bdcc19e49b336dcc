/*
 * testutil.h - helpers shared by the cmocka tests.
 *
 * sc_check_close prints want, got, tolerance and the quantity's name on a
 * failure (after ERFA's t_erfa_c), then fails the test.
 */
#ifndef SELFCAL_TESTUTIL_H
#define SELFCAL_TESTUTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

/* |got - want| <= tol, else print and fail */
void tu_close(double got, double want, double tol, const char *what);
/* |got - want| <= rel * max(|want|, floor) */
void tu_close_rel(double got, double want, double rel, double floor, const char *what);
/* read a whole file into a malloc'd NUL-terminated buffer (test side only) */
char *tu_read_file(const char *path);

#define TU_CLOSE(got, want, tol) tu_close((got), (want), (tol), #got)

#endif
