/*
 * fuzz_common.h - what the daemon's harnesses share: a fuzz input as a
 * state file's text, optionally sealed with the "end N CRC32" line the
 * reader demands (so that the record parser is reached, not only the
 * checksum test).  Header-only; each harness includes it once.
 */
#ifndef SELFCAL_SD_FUZZ_COMMON_H
#define SELFCAL_SD_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scd_state.h"

/*
 * fuzz_state_text - a malloc'd NUL-terminated text from data[0..size):
 * when seal, the bytes (up to the first NUL, a newline added if missing)
 * followed by "end N CRC" with N the lines not starting with '#' and the
 * CRC over all of it, as scd_state's writer makes it; else the bytes as
 * they are.  NULL when out of memory.
 */
static char *
fuzz_state_text(const uint8_t *data, size_t size, int seal)
{
    size_t len = strnlen((const char *)data, size), i;
    long lines = 0;
    char *t = malloc(len + 48);
    if (!t)
        return NULL;
    memcpy(t, data, len);
    t[len] = '\0';
    if (!seal)
        return t;
    if (len > 0 && t[len - 1] != '\n')
        t[len++] = '\n';
    for (i = 0; i < len; i++)
        if ((i == 0 || t[i - 1] == '\n') && t[i] != '#')
            lines++;
    snprintf(t + len, 48, "end %ld %08lx\n", lines, scd_state_crc32(t, len));
    return t;
}

#endif
