/* cli.c - see cli.h */
#define _POSIX_C_SOURCE 200809L /* mkstemp, fchmod, lstat, umask */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "selfcal/version.h"
#include "selfcal/parse.h"
#include "selfcal/status.h"

static const char *g_prog = "selfcal";

void
cli_set_prog(const char *prog)
{
    g_prog = prog;
}

const char *
cli_prog(void)
{
    return g_prog;
}

int
cli_usage_error(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", g_prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(%s --help for the options)\n", g_prog);
    return -1;
}

int
cli_parse_list(const char *opt, const char *s, int nmin, int nmax, double *v,
               const char *form)
{
    const char *p = s;
    int n = 0;
    for (;;) {
        const char *end;
        if (n == nmax)
            return cli_usage_error("%s: too many values in '%s'", opt, s);
        /* decimal notation only, as the files (selfcal/parse.h) */
        if (sc_parse_decimal(p, &end, &v[n]) != SC_OK || (*end && *end != ','))
            return cli_usage_error("%s: expected %s, got '%s'", opt, form, s);
        n++;
        if (!*end)
            break;
        p = end + 1;
    }
    if (n < nmin)
        return cli_usage_error("%s: expected %s, got too few values", opt, form);
    return n;
}

int
cli_parse_double(const char *opt, const char *s, double *x)
{
    return cli_parse_list(opt, s, 1, 1, x, "a number") < 0 ? -1 : 0;
}

int
cli_parse_int(const char *opt, const char *s, int lo, int hi, int *x)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (end == s || *end || errno == ERANGE || v < lo || v > hi)
        return cli_usage_error("%s: expected an integer in [%d, %d], got '%s'", opt, lo, hi, s);
    *x = (int)v;
    return 0;
}

int
cli_parse_choice(const char *opt, const char *s, const char *const *names, int n,
                 int *out)
{
    int i;
    for (i = 0; i < n; i++)
        if (strcmp(s, names[i]) == 0) {
            *out = i;
            return 0;
        }
    return cli_usage_error("%s: unknown value '%s'", opt, s);
}

int
cli_parse_ulong(const char *opt, const char *s, unsigned long *x)
{
    char *end;
    errno = 0;
    if (!*s || *s == '-')
        return cli_usage_error("%s: expected a non-negative integer, got '%s'", opt, s);
    *x = strtoul(s, &end, 10);
    if (*end || errno == ERANGE)
        return cli_usage_error("%s: expected a non-negative integer, got '%s'", opt, s);
    return 0;
}

int
cli_check_range(const char *opt, double x, double lo, double hi, const char *why)
{
    if (!(x >= lo && x <= hi))
        return cli_usage_error("%s: %s (got %g)", opt, why, x);
    return 0;
}

/* the mode a new file would get: 0666 less the umask */
static mode_t
new_file_mode(void)
{
    mode_t m = umask(022);
    umask(m);
    return 0666 & ~m;
}

int
cli_out_open(cli_out *o, const char *path)
{
    struct stat sb;
    mode_t mode = new_file_mode();
    int fd;
    memset(o, 0, sizeof *o);
    if (!path || !strcmp(path, "-")) {
        o->f = stdout;
        o->path = "(stdout)";
        o->is_stdout = 1;
        return 0;
    }
    o->path = path;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        if (!(o->f = fopen(path, "w"))) /* a device or FIFO: in place */
            goto fail;
        return 0;
    }
    if (stat(path, &sb) == 0)
        mode = sb.st_mode & 07777;
    if (!(o->tmp = malloc(strlen(path) + 8)))
        goto fail;
    sprintf(o->tmp, "%s.XXXXXX", path);
    if ((fd = mkstemp(o->tmp)) < 0)
        goto fail;
    if (fchmod(fd, mode) != 0 || !(o->f = fdopen(fd, "w"))) {
        int e = errno;
        close(fd);
        remove(o->tmp);
        errno = e;
        goto fail;
    }
    return 0;
fail:
    fprintf(stderr, "%s: %s: cannot open for writing: %s\n", g_prog, path, strerror(errno));
    free(o->tmp);
    o->tmp = NULL;
    o->f = NULL;
    return -1;
}

int
cli_out_close(cli_out *o, int ok)
{
    int bad;
    if (!o->f)
        return -1;
    bad = fflush(o->f) != 0 || ferror(o->f);
    if (o->tmp && !bad && ok)
        bad = fsync(fileno(o->f)) != 0; /* complete on disk before it replaces the target */
    if (!o->is_stdout)
        bad |= fclose(o->f) != 0;
    if (bad && ok)
        fprintf(stderr, "%s: %s: write error: %s\n", g_prog, o->path, strerror(errno));
    ok = ok && !bad;
    if (o->tmp) {
        if (ok && rename(o->tmp, o->path) != 0) {
            fprintf(stderr, "%s: %s: cannot replace it with %s: %s\n", g_prog, o->path, o->tmp,
                    strerror(errno));
            ok = 0;
        }
        if (!ok)
            remove(o->tmp); /* ours (mkstemp made it); the target is untouched */
        free(o->tmp);
    }
    o->tmp = NULL;
    o->f = NULL;
    return ok ? 0 : -1;
}

/* cli_parse's getopt_long values: a table entry is 256 + its index (so a
 * short letter and its long name arrive as one entry), then help and
 * version when the table lacks them */
#define CLI_VAL0 256

/* the entry whose letter is k, or -1 */
static int
short_index(const cli_opt *opts, int n, int k)
{
    int i;
    for (i = 0; i < n; i++)
        if (k && opts[i].key == k)
            return i;
    return -1;
}

/* "--name[=value]" as typed, without the value */
static const char *
typed_name(const char *a, char *buf, size_t cap)
{
    size_t len = strcspn(a, "=");
    snprintf(buf, cap, "%.*s", (int)(len < cap ? len : cap - 1), a);
    return buf;
}

/* getopt_long returned '?' or ':' (opterr 0): say why in one line */
static int
option_error(const cli_opt *opts, int n, char **argv, int ix)
{
    char buf[64];
    int k, m = 0;
    if (optopt >= CLI_VAL0) {   /* a known long option: value missing or not wanted */
        k = optopt - CLI_VAL0;
        if (k < n && opts[k].arg == CLI_VALUE)
            return cli_usage_error("%s needs a value", opts[k].name);
        return cli_usage_error("%s takes no value",
                               k < n ? opts[k].name : k == n ? "--help" : "--version");
    }
    if (optopt) {               /* a short option */
        k = short_index(opts, n, optopt);
        if (k >= 0 && opts[k].arg == CLI_VALUE)
            return cli_usage_error("-%c needs a value", optopt);
        return cli_usage_error("unknown option '-%c'", optopt);
    }
    /* an unknown long option, or a prefix of several */
    typed_name(argv[ix], buf, sizeof buf);
    for (k = 0; k < n; k++)
        m += opts[k].name && strlen(buf) > 2 && !strncmp(opts[k].name, buf, strlen(buf));
    return cli_usage_error(m > 1 ? "ambiguous option '%s'" : "unknown option '%s'", buf);
}

/* the struct option array and the optstring of a table */
static int
build_getopt(const cli_opt *opts, int n, struct option *lo, char *shorts)
{
    int i, nl = 0, ns = 0, have_h = short_index(opts, n, 'h') >= 0;
    shorts[ns++] = '-';   /* operands in order, as option 1 */
    for (i = 0; i < n; i++) {
        if (opts[i].name) {
            lo[nl].name = opts[i].name + 2;
            lo[nl].has_arg = opts[i].arg == CLI_VALUE ? required_argument : no_argument;
            lo[nl].flag = NULL;
            lo[nl++].val = CLI_VAL0 + i;
        }
        if (opts[i].key) {
            shorts[ns++] = opts[i].key;
            if (opts[i].arg == CLI_VALUE)
                shorts[ns++] = ':';
        }
    }
    if (!have_h)
        shorts[ns++] = 'h';
    shorts[ns] = '\0';
    lo[nl].name = "help", lo[nl].has_arg = no_argument, lo[nl].flag = NULL;
    lo[nl++].val = CLI_VAL0 + n;
    lo[nl].name = "version", lo[nl].has_arg = no_argument, lo[nl].flag = NULL;
    lo[nl++].val = CLI_VAL0 + n + 1;
    memset(&lo[nl], 0, sizeof lo[nl]);
    return have_h;
}

int
cli_parse(int argc, char **argv, const cli_opt *opts, cli_set_fn set, void *ctx)
{
    struct option lo[CLI_MAX_OPTS + 3];
    char shorts[3 * CLI_MAX_OPTS + 4];
    int n = 0, c, have_h;
    while (opts[n].name || opts[n].key)
        n++;
    if (n > CLI_MAX_OPTS)
        return cli_usage_error("internal error: more than %d options", CLI_MAX_OPTS);
    have_h = build_getopt(opts, n, lo, shorts);
    opterr = 0;
    optind = 0;   /* glibc: a full reset */
    while ((c = getopt_long(argc, argv, shorts, lo, NULL)) != -1) {
        char typed[3] = "-?";
        int k, ix = optind - 1;
        if (c == 1) {
            if (set(ctx, NULL, optarg) < 0)
                return -1;
            continue;
        }
        if (c == '?' || c == ':')
            return option_error(opts, n, argv, ix);
        if (c == CLI_VAL0 + n || (c == 'h' && !have_h))
            return CLI_HELP;
        if (c == CLI_VAL0 + n + 1) {
            printf("%s (selfcal) %s\n", g_prog, SELFCAL_VERSION_STRING);
            return CLI_VERSION;
        }
        if (c >= CLI_VAL0) {
            k = c - CLI_VAL0;
            if (set(ctx, opts[k].name, optarg) < 0)
                return -1;
            continue;
        }
        typed[1] = (char)c;
        if ((k = short_index(opts, n, c)) < 0)   /* not reached: getopt knows the letters */
            return cli_usage_error("unknown option '-%c'", c);
        if (set(ctx, typed, opts[k].arg == CLI_VALUE ? optarg : NULL) < 0)
            return -1;
    }
    for (; optind < argc; optind++)   /* after "--" */
        if (set(ctx, NULL, argv[optind]) < 0)
            return -1;
    return CLI_RUN;
}
