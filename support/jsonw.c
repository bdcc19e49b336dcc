/* jsonw.c - see jsonw.h */
#include <math.h>

#include "jsonw.h"

void
jsonw_init(jsonw *w, FILE *f)
{
    w->f = f;
    w->depth = 0;
    w->count[0] = 0;
    w->n_nonfinite = 0;
}

static void
put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

/* separator, indentation and key of the next member */
static void
member(jsonw *w, const char *key)
{
    int i;
    if (w->depth > 0 && w->count[w->depth]++ > 0)
        fputc(',', w->f);
    if (w->depth > 0)
        fputc('\n', w->f);
    for (i = 0; i < w->depth; i++)
        fputs("  ", w->f);
    if (key) {
        put_string(w->f, key);
        fputs(": ", w->f);
    }
}

static void
open_level(jsonw *w, const char *key, char c)
{
    member(w, key);
    fputc(c, w->f);
    if (w->depth + 1 < JSONW_MAX_DEPTH)
        w->depth++;
    w->count[w->depth] = 0;
    w->close[w->depth] = c == '{' ? '}' : ']';
}

void jsonw_object(jsonw *w, const char *key) { open_level(w, key, '{'); }
void jsonw_array(jsonw *w, const char *key) { open_level(w, key, '['); }

void
jsonw_end(jsonw *w)
{
    int i;
    char c;
    if (w->depth <= 0)
        return;
    c = w->close[w->depth];
    w->depth--;
    fputc('\n', w->f);
    for (i = 0; i < w->depth; i++)
        fputs("  ", w->f);
    fputc(c, w->f);
    if (w->depth == 0)
        fputc('\n', w->f);
}

void
jsonw_num(jsonw *w, const char *key, double x)
{
    member(w, key);
    if (isfinite(x)) {
        fprintf(w->f, "%.17g", x);
    } else {
        fputs("null", w->f);
        w->n_nonfinite++;
    }
}

void
jsonw_int(jsonw *w, const char *key, long x)
{
    member(w, key);
    fprintf(w->f, "%ld", x);
}

void
jsonw_bool(jsonw *w, const char *key, int x)
{
    member(w, key);
    fputs(x ? "true" : "false", w->f);
}

void
jsonw_str(jsonw *w, const char *key, const char *s)
{
    member(w, key);
    put_string(w->f, s ? s : "");
}

void
jsonw_nums(jsonw *w, const char *key, const double *x, int n)
{
    int i;
    jsonw_array(w, key);
    for (i = 0; i < n; i++)
        jsonw_num(w, NULL, x[i]);
    jsonw_end(w);
}
