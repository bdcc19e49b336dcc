/*
 * textfile.h - a whole text file into memory, for the readers of support/
 * that parse a file at once (EOP, TLE, CPF, orbit messages): bounded in
 * size, refused when it holds a NUL byte (not a text file), the reason in
 * words with the path.  Prefix textfile_.
 */
#ifndef SELFCAL_SUPPORT_TEXTFILE_H
#define SELFCAL_SUPPORT_TEXTFILE_H

#include <stddef.h>

/* textfile_read - the file's bytes, NUL-terminated (malloc'd; free), its
 * length in *len (may be NULL); NULL with "PATH: why" in err when it
 * cannot be opened or read, is larger than max_bytes or holds a NUL */
char *textfile_read(const char *path, long max_bytes, size_t *len, char *err, size_t n);

#endif
