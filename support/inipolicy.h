/*
 * inipolicy.h - one INI reading policy for every configuration file we
 * read with inih (selfcald's, daemon/scd_conf.c, and selfcal-replay's
 * --config, support/prepconf.c): the strict one.
 *
 * inih is fed through our own line reader, which counts physical lines
 * (Debian's libinih calls the handler without a line number), so every
 * message is "NAME:LINE: what" with the line of the key.  Refused, each at
 * its line, with the first error of the file kept:
 *   - a line longer than inih's buffer (INIPOLICY_LINE_MAX characters
 *     before the newline): inih would split it and parse the rest as a
 *     line of its own (a 199-character comment followed by
 *     "min_el_deg = 60" set the cut-off), and count one line too many;
 *   - a continuation line (an indented line after a key: inih's
 *     INI_ALLOW_MULTILINE, on in Debian's build, would hand it to the
 *     handler as a second value of the key above);
 *   - a key given twice, a section given twice (inih would let the last
 *     one win silently), a section not in the caller's list, a key before
 *     any section;
 *   - inih's syntax errors (neither "[section]" nor "key = value").
 * What a key means is the caller's: its handler gets section, key, value
 * and the line, and refuses a value with inipolicy_fail.  Support code:
 * prefix inipolicy_.
 */
#ifndef SELFCAL_SUPPORT_INIPOLICY_H
#define SELFCAL_SUPPORT_INIPOLICY_H

#include <stddef.h>
#include <stdio.h>

/* the longest line taken, newline not counted: inih's buffer (Debian's
 * INI_MAX_LINE 200) less the room for "\r\n\0" (ini.h) */
#define INIPOLICY_LINE_MAX 197
#define INIPOLICY_MSG_MAX 600

typedef struct inipolicy inipolicy;

/* a key: 0 taken, -1 refused (the handler said why with inipolicy_fail) */
typedef int (*inipolicy_key_fn)(inipolicy *ip, void *user, int line, const char *section,
                                const char *key, const char *value);

struct inipolicy_seen {
    char section[64], key[64];   /* key "=" = the section header */
    int line;
};

struct inipolicy {
    /* given */
    const char *name;              /* the file's name in messages */
    const char *const *sections;   /* the sections known */
    int n_sections;
    inipolicy_key_fn key;
    void *user;
    /* the parse: private */
    FILE *f;
    const char *text;
    int line;                      /* physical lines read so far */
    int after_key;                 /* inih would take an indented line as a
                                      continuation of the key above */
    struct inipolicy_seen *seen;
    int n_seen, cap_seen;
    /* the first error of the file */
    int have_err, err_line;        /* err_line 0: the file as a whole */
    char err[INIPOLICY_MSG_MAX];
};

/*
 * inipolicy_parse_file / _text - parse f (or text in memory) with the
 * policy.  ip->name, sections, n_sections, key and user given; the rest is
 * set here.  Returns 0, or -1 with the first error "NAME:LINE: why" (or
 * "NAME: why") in ip->err and its line in ip->err_line.  ip->line is the
 * number of lines read.  Call inipolicy_fini after.
 */
int inipolicy_parse_file(inipolicy *ip, FILE *f);
int inipolicy_parse_text(inipolicy *ip, const char *text);

/* inipolicy_fail - record an error at line (0: the file as a whole); the
 * first of the file (the lowest line) is kept */
void inipolicy_fail(inipolicy *ip, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* inipolicy_line_of - the line where [section] key was given, 0 = not */
int inipolicy_line_of(const inipolicy *ip, const char *section, const char *key);

void inipolicy_fini(inipolicy *ip);

#endif
