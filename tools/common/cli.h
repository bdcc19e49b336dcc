/*
 * cli.h - command-line value parsing shared by the tools: every error is
 * one line "PROG: OPTION: what is wrong" on stderr, plus a pointer to
 * --help.  Tools code (not lib/).
 */
#ifndef SELFCAL_TOOLS_CLI_H
#define SELFCAL_TOOLS_CLI_H

#include <stdio.h>

/* the program name used in messages (a string literal, kept by pointer) */
void cli_set_prog(const char *prog);
const char *cli_prog(void);

/* print "PROG: <formatted>" and the --help hint; returns -1 */
int cli_usage_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* "x1,x2,..." -> v[]: between nmin and nmax finite numbers; returns the
 * count, or -1 after a message naming opt and the expected form */
int cli_parse_list(const char *opt, const char *s, int nmin, int nmax, double *v,
                   const char *form);
int cli_parse_double(const char *opt, const char *s, double *x);
int cli_parse_int(const char *opt, const char *s, int lo, int hi, int *x);
int cli_parse_ulong(const char *opt, const char *s, unsigned long *x);

/* an option's (or operand's) handler: 0 taken, -1 error (message printed) */
typedef int (*cli_set_fn)(void *ctx, const char *name, const char *value);
/*
 * cli_parse - the command line through getopt_long, driven by a table:
 * every long option as "--name=value" or "--name value", short ones as
 * "-k value", "-kvalue" or clustered flags "-qk value"; -h/--help and
 * --version are added when the table lacks them.  Options and operands
 * are handed to set() in command-line order (getopt's RETURN_IN_ORDER,
 * the order the tools' hand loops kept), operands with opt NULL:
 *   set(ctx, "--name" or "-k" (as typed), value or NULL for a flag)
 *   set(ctx, NULL, operand)
 * Everything after "--" is an operand.  An unknown option, a missing
 * value or a value given to a flag is one line "PROG: ..." and the --help
 * hint (opterr is 0: getopt's own messages are not printed).
 * Returns CLI_RUN, CLI_HELP (-h/--help: the caller prints its usage),
 * CLI_VERSION (printed here: "PROG (selfcal) VERSION" on stdout), or -1 (set() failed, or a
 * usage error, its message printed).
 */
enum { CLI_FLAG = 0, CLI_VALUE = 1 };
enum { CLI_RUN = 0, CLI_HELP = 1, CLI_VERSION = 2 };
typedef struct {
    const char *name;   /* "--name", or NULL: a short option only */
    char key;           /* the short option's letter, or 0 */
    int arg;            /* CLI_FLAG or CLI_VALUE */
} cli_opt;
#define CLI_OPT_END {NULL, 0, 0}
#define CLI_MAX_OPTS 160
int cli_parse(int argc, char **argv, const cli_opt *opts, cli_set_fn set, void *ctx);
/* s must be one of names[0..n-1]; *out its index */
int cli_parse_choice(const char *opt, const char *s, const char *const *names, int n,
                     int *out);

/* cli_check_range - lo <= x <= hi, or -1 after "OPT: why (got X)" */
int cli_check_range(const char *opt, double x, double lo, double hi, const char *why);

/*
 * An output file named by the user, written so that an error never costs
 * what was there and never removes what the tool did not create:
 *   - NULL or "-": stdout;
 *   - an existing target that is not a regular file (a device, a FIFO, a
 *     terminal): written in place, never renamed over or removed;
 *   - otherwise a temporary file beside the target (same directory,
 *     mkstemp "PATH.XXXXXX", the target's mode or 0666 & ~umask), renamed
 *     over the target only when complete; on error only that temporary
 *     file is removed, and the target is as it was.
 * cli_out_open prints "PROG: PATH: why" and returns -1 when it cannot.
 * cli_out_close(o, ok): ok = the caller's writing succeeded; flushes,
 * closes, renames (ok) or removes the temporary (not ok, or a failure
 * here).  Returns 0 when the output is complete, -1 otherwise (a message
 * printed for the failures it found itself).
 */
typedef struct {
    FILE *f;
    const char *path;    /* the target, "(stdout)" for stdout */
    char *tmp;           /* malloc'd temporary name, or NULL when direct */
    int is_stdout;
} cli_out;

int cli_out_open(cli_out *o, const char *path);
int cli_out_close(cli_out *o, int ok);

#endif
