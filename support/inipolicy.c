/*
 * inipolicy.c - the strict INI reading policy over inih (inipolicy.h).
 *
 * The reader sees each physical line before inih does and classifies it
 * as inih will (ini.h r55: a comment if it starts, after blanks, with ';'
 * or '#' or is empty; with INI_ALLOW_MULTILINE a continuation if indented
 * after a key; a section if it starts with '['; else a key).  Lines it
 * refuses reach inih as an empty line, so nothing of them is parsed;
 * section lines always reach it, so the keys after a refused section are
 * still filed under their own section.  Debian's libinih 55 was checked
 * (its options are run-time variables there): multiline and inline ';'
 * comments on, a 200-byte stack buffer, no handler line numbers.
 */
#include "inipolicy.h"

#include <ini.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void
inipolicy_fail(inipolicy *ip, int line, const char *fmt, ...)
{
    char msg[INIPOLICY_MSG_MAX - 80];
    va_list ap;
    /* keep the first error: the lowest line; one without a line (the file
     * as a whole) neither replaces nor is replaced */
    if (ip->have_err && (line <= 0 || ip->err_line <= 0 || ip->err_line <= line))
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    ip->have_err = 1;
    ip->err_line = line > 0 ? line : 0;
    if (line > 0)
        snprintf(ip->err, sizeof(ip->err), "%s:%d: %s", ip->name, line, msg);
    else
        snprintf(ip->err, sizeof(ip->err), "%s: %s", ip->name, msg);
}

int
inipolicy_line_of(const inipolicy *ip, const char *section, const char *key)
{
    int i;
    for (i = 0; i < ip->n_seen; i++)
        if (!strcmp(ip->seen[i].section, section) && !strcmp(ip->seen[i].key, key))
            return ip->seen[i].line;
    return 0;
}

/* the key under which a section's header is remembered: inih ends a key's
 * name at '=' or ':', so no key is called "=" */
#define SECTION_MARK "="

static int
remember(inipolicy *ip, const char *section, const char *key)
{
    struct inipolicy_seen *s;
    if (ip->n_seen == ip->cap_seen) {
        int cap = ip->cap_seen ? 2 * ip->cap_seen : 64;
        if (!(s = realloc(ip->seen, (size_t)cap * sizeof(*s))))
            return -1;
        ip->seen = s;
        ip->cap_seen = cap;
    }
    s = &ip->seen[ip->n_seen++];
    snprintf(s->section, sizeof(s->section), "%s", section);
    snprintf(s->key, sizeof(s->key), "%s", key);
    s->line = ip->line;
    return 0;
}

static int
known(const inipolicy *ip, const char *section)
{
    int i;
    for (i = 0; i < ip->n_sections; i++)
        if (!strcmp(ip->sections[i], section))
            return 1;
    return 0;
}

/* a "[name]" line: unknown or repeated sections refused at their line */
static void
check_section(inipolicy *ip, const char *start)
{
    char name[64];
    const char *end = strchr(start + 1, ']');
    size_t len;
    int first;
    if (!end)
        return;  /* inih's syntax error */
    len = (size_t)(end - start - 1);
    if (len >= sizeof(name)) {
        inipolicy_fail(ip, ip->line, "section name longer than %d characters",
                       (int)sizeof(name) - 1);
        return;
    }
    memcpy(name, start + 1, len);
    name[len] = '\0';
    if (!known(ip, name)) {
        inipolicy_fail(ip, ip->line, "unknown section [%s]", name);
        return;
    }
    if ((first = inipolicy_line_of(ip, name, SECTION_MARK)) > 0) {
        inipolicy_fail(ip, ip->line, "[%s]: section given twice (first at line %d): "
                       "give each section once", name, first);
        return;
    }
    if (remember(ip, name, SECTION_MARK) < 0)
        inipolicy_fail(ip, ip->line, "out of memory");
}

/* what inih will make of the line; 0 = hand it over, -1 = refused */
static int
classify(inipolicy *ip, const char *line)
{
    const char *start = line;
    if (ip->line == 1 && !strncmp(start, "\xEF\xBB\xBF", 3))
        start += 3;  /* inih skips a UTF-8 BOM (INI_ALLOW_BOM) */
    while (*start == ' ' || *start == '\t' || *start == '\r' || *start == '\n' ||
           *start == '\v' || *start == '\f')
        start++;
    if (!*start || *start == ';' || *start == '#')
        return 0;  /* comment or blank: inih keeps its "key above" */
    if (ip->after_key && start > line) {
        inipolicy_fail(ip, ip->line, "continuation line (an indented line after a key): "
                       "not supported: give the value on the key's line");
        return -1;
    }
    if (*start == '[') {
        ip->after_key = 0;
        check_section(ip, start);
        return 0;
    }
    ip->after_key = 1;
    return 0;
}

static int
next_char(inipolicy *ip)
{
    if (ip->f)
        return fgetc(ip->f);
    return *ip->text ? (unsigned char)*ip->text++ : EOF;
}

/* inih's reader: one physical line per call, however long */
static char *
reader(char *str, int num, void *stream)
{
    inipolicy *ip = stream;
    int ch = 0, too_long = 0, nul = 0, max = num - 3;  /* room for "\r\n\0" */
    size_t len = 0;
    for (;;) {
        if ((ch = next_char(ip)) == EOF)
            break;
        if (ch == '\n') {
            str[len++] = '\n';
            break;
        }
        if (ch == '\0')
            nul = 1;
        else if (len < (size_t)max + (ch == '\r'))  /* a '\r' before '\n' is not counted */
            str[len++] = (char)ch;
        else
            too_long = 1;
    }
    if (ch == EOF && len == 0 && !too_long && !nul)
        return NULL;
    str[len] = '\0';
    ip->line++;
    if (too_long || nul) {
        if (too_long)
            inipolicy_fail(ip, ip->line, "line longer than %d characters: refused (not "
                           "split: the rest would be read as a line of its own)", max);
        else
            inipolicy_fail(ip, ip->line, "NUL byte in the line");
        snprintf(str, (size_t)num, "\n");
        return str;
    }
    if (classify(ip, str) < 0)
        snprintf(str, (size_t)num, "\n");
    return str;
}

static int
handler(void *user, const char *section, const char *name, const char *value)
{
    inipolicy *ip = user;
    int first;
    if (!section[0]) {
        inipolicy_fail(ip, ip->line, "%s: a key before any [section]", name);
        return 1;
    }
    if (!known(ip, section))
        return 1;  /* refused at its header */
    if (!name[0]) {
        inipolicy_fail(ip, ip->line, "[%s]: a value without a key", section);
        return 1;
    }
    if ((first = inipolicy_line_of(ip, section, name)) > 0) {
        inipolicy_fail(ip, ip->line, "[%s] %s: given twice (first at line %d)", section, name,
                       first);
        return 1;
    }
    if (remember(ip, section, name) < 0) {
        inipolicy_fail(ip, ip->line, "out of memory");
        return 1;
    }
    ip->key(ip, ip->user, ip->line, section, name, value);
    return 1;  /* go on: later errors are not reported, but the lines count */
}

static int
parse(inipolicy *ip)
{
    int ret;
    ip->line = 0;
    ip->after_key = 0;
    ip->n_seen = 0;
    ip->have_err = ip->err_line = 0;
    ip->err[0] = '\0';
    ret = ini_parse_stream(reader, ip, handler, ip);
    if (ret > 0)
        inipolicy_fail(ip, ret, "syntax error: expected '[section]' or 'key = value'");
    else if (ret < 0)
        inipolicy_fail(ip, 0, ret == -2 ? "out of memory" : "cannot read");
    if (ip->f && ferror(ip->f))
        inipolicy_fail(ip, 0, "read error");
    return ip->have_err ? -1 : 0;
}

int
inipolicy_parse_file(inipolicy *ip, FILE *f)
{
    ip->f = f;
    ip->text = NULL;
    return parse(ip);
}

int
inipolicy_parse_text(inipolicy *ip, const char *text)
{
    ip->f = NULL;
    ip->text = text;
    return parse(ip);
}

void
inipolicy_fini(inipolicy *ip)
{
    free(ip->seen);
    ip->seen = NULL;
    ip->n_seen = ip->cap_seen = 0;
}
