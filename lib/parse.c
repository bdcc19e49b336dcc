/* parse.c - strict decimal numbers (selfcal/parse.h) */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "selfcal/parse.h"
#include "selfcal/status.h"

static int
is_digit(char c)
{
    return c >= '0' && c <= '9';
}

int
sc_parse_decimal(const char *s, const char **end, double *x)
{
    const char *p = s;
    char buf[128];
    size_t len;
    int nd = 0;
    double y;

    if (end)
        *end = s;
    if (*p == '+' || *p == '-')
        p++;
    for (; is_digit(*p); p++)
        nd++;
    if (*p == '.')
        for (p++; is_digit(*p); p++)
            nd++;
    if (nd == 0)
        return SC_EPARSE;
    if (*p == 'e' || *p == 'E') {
        const char *q = p + 1;
        if (*q == '+' || *q == '-')
            q++;
        if (is_digit(*q)) {           /* else "5e" is the number 5, then "e" */
            while (is_digit(*q))
                q++;
            p = q;
        }
    }
    /* strtod on exactly these characters: it cannot read further (a
     * following "x1p3" after "0" is not taken) nor differently */
    len = (size_t)(p - s);
    if (len < sizeof(buf)) {
        memcpy(buf, s, len);
        buf[len] = '\0';
        errno = 0;
        y = strtod(buf, NULL);
    } else {
        char *tail;
        errno = 0;
        y = strtod(s, &tail);
        if (tail != p)
            return SC_EPARSE;
    }
    if (end)
        *end = p;
    if (!isfinite(y) || (errno == ERANGE && fabs(y) > 1.0))
        return SC_EDOMAIN;
    *x = y;
    return SC_OK;
}

int
sc_parse_decimal_all(const char *s, double *x)
{
    const char *end;
    double y;
    int st;
    while (*s == ' ' || *s == '\t')
        s++;
    if ((st = sc_parse_decimal(s, &end, &y)) != SC_OK)
        return st;
    while (*end == ' ' || *end == '\t')
        end++;
    if (*end)
        return SC_EPARSE;
    *x = y;
    return SC_OK;
}
