/*
 * cli.h - command-line value parsing shared by the tools: every error is
 * one line "PROG: OPTION: what is wrong" on stderr, plus a pointer to
 * --help.  Tools code (not lib/).
 */
#ifndef SELFCAL_TOOLS_CLI_H
#define SELFCAL_TOOLS_CLI_H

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

/*
 * cli_take_value - the value of the option argv[*i], given as
 * "--name=value" or as the next argument (then *i is advanced), handed to
 * set(ctx, name, value); returns set's result, or -1 with a message when
 * no value follows.
 */
typedef int (*cli_set_fn)(void *ctx, const char *name, const char *value);
int cli_take_value(int argc, char **argv, int *i, cli_set_fn set, void *ctx);
/* s must be one of names[0..n-1]; *out its index */
int cli_parse_choice(const char *opt, const char *s, const char *const *names, int n,
                     int *out);

#endif
