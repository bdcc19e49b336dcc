/*
 * io_err.h - the I/O layer's error text: every parser and reader of
 * io/io_* reports into a caller's (err, n) buffer the same way.
 */
#ifndef SELFCAL_IO_ERR_H
#define SELFCAL_IO_ERR_H

#include <stddef.h>

/* io_fail - vsnprintf fmt into err[n] (when err and n), return -1 */
int io_fail(char *err, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#endif
