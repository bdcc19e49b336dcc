/*
 * textfile.c - a whole text file into memory (textfile.h).
 */
#include "textfile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

char *
textfile_read(const char *path, long max_bytes, size_t *len, char *err, size_t n)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long sz;
    if (!f) {
        snprintf(err, n, "%s: %s", path, strerror(errno));
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (sz = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        snprintf(err, n, "%s: cannot read (not a regular file?)", path);
        fclose(f);
        return NULL;
    }
    if (sz > max_bytes) {
        snprintf(err, n, "%s: larger than %ld MB", path, max_bytes >> 20);
        fclose(f);
        return NULL;
    }
    if (!(buf = malloc((size_t)sz + 1))) {
        snprintf(err, n, "%s: out of memory", path);
        fclose(f);
        return NULL;
    }
    if (fread(buf, 1, (size_t)sz, f) != (size_t)sz) {
        snprintf(err, n, "%s: read error", path);
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    buf[sz] = '\0';
    if (strlen(buf) != (size_t)sz) {
        snprintf(err, n, "%s: a NUL byte in the file (not a text file)", path);
        free(buf);
        return NULL;
    }
    if (len)
        *len = (size_t)sz;
    return buf;
}
