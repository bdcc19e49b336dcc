/* io_err.c - see io_err.h */
#include <stdarg.h>
#include <stdio.h>

#include "io_err.h"

int
io_fail(char *err, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (err && n)
        vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}
