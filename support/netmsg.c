/*
 * netmsg.c - the network messages as JSON through json-c (netmsg.h,
 * docs/net-schema.md).
 *
 * Doubles are handed to json-c as json_object_new_double_s with our own
 * text, so that the serialisation is %.17g (the shortest form that
 * round-trips is not needed: 17 significant digits always do, C99 7.20.1.3
 * with a correctly rounding strtod, as glibc's) and independent of json-c's
 * process-wide double format.  The tokener runs in strict mode.
 */
#include "netmsg.h"

#include <json-c/json.h>

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfcal/campaign.h"

/* ---- errors ---------------------------------------------------------------- */

typedef struct {
    char *why;
    size_t n;
} ectx;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static int
fail(ectx *e, const char *fmt, ...)
{
    va_list ap;
    if (e->why && e->n) {
        va_start(ap, fmt);
        vsnprintf(e->why, e->n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* ---- shared ---------------------------------------------------------------- */

static const char *const kind_names[] = {"", "pass", "radar", "corr"};
static const char *const status_names[] = {"estimated", "not_wanted", "held_sigma",
                                           "held_vif", "held_noinfo", "reference"};
static const char *const tag_names[] = {"receive", "transmit", "bounce"};

/* the columns of a pass's points */
enum { PF_TAI_S, PF_TAI_F, PF_RANGE, PF_AZ, PF_EL, PF_FLAGS, PF_SR, PF_SA, PF_SE,
       PF_REFR_D, PF_REFR_B, PF_DDE, PF_DBE, PF_N };
static const char *const point_fields[PF_N] = {
    "tai_s", "tai_f", "range_m", "az_rad", "el_rad", "flags", "sigma_range_m",
    "sigma_az_rad", "sigma_el_rad", "refr_delay_m", "refr_bend_rad", "refr_ddelay_del_m_rad",
    "refr_dbend_del"};
#define PF_REQUIRED 9

const char *
netmsg_status_name(int status)
{
    return status >= 0 && status <= SC_CAMP_REFERENCE ? status_names[status] : "";
}

int
netmsg_pm_term(int term)
{
    return term >= SC_CT_CA && term <= SC_CT_ACES;
}

int
netmsg_id_ok(const char *s)
{
    size_t i, n = s ? strlen(s) : 0;
    if (n < 1 || n >= NETMSG_ID_MAX)
        return 0;
    for (i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '.' || c == '-'))
            return 0;
    }
    return 1;
}

uint64_t
netmsg_digest(const void *buf, size_t len, uint64_t seed)
{
    const unsigned char *p = buf;
    uint64_t h = seed;
    size_t i;
    for (i = 0; i < len; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

void
netmsg_radar_defaults(netmsg_radar *r)
{
    memset(r, 0, sizeof *r);
    r->estimate = SC_CT_DEFAULT_SET;
    r->sigma[0] = 5.0;
    r->sigma[1] = 0.14e-3;
    r->sigma[2] = 0.14e-3;
    r->tag_ref = SC_TAG_RECEIVE;
}

/* ---- encoding --------------------------------------------------------------- */

/* a double as JSON text: %.17g, with ".0" when it would read back as an
 * integer (json-c makes "1" and "-0" integers) */
static json_object *
jdbl(double x)
{
    char s[40];
    snprintf(s, sizeof s - 2, "%.17g", x);
    if (!strpbrk(s, ".eE"))
        strcat(s, ".0");
    return json_object_new_double_s(x, s);
}

typedef struct {
    ectx e;
    int bad;                      /* a non-finite number or a failed add */
} enc;

static void
put(enc *w, json_object *o, const char *key, json_object *v)
{
    if (!v || json_object_object_add(o, key, v) < 0) {
        json_object_put(v);
        w->bad = 1;
    }
}

static void
put_dbl(enc *w, json_object *o, const char *key, double x)
{
    if (!isfinite(x)) {
        if (!w->bad)
            fail(&w->e, "%s: not a finite number", key);
        w->bad = 2;
        return;
    }
    put(w, o, key, jdbl(x));
}

static json_object *
jdbls(enc *w, const char *what, const double *x, int n)
{
    json_object *a = json_object_new_array_ext(n);
    int i;
    for (i = 0; a && i < n; i++) {
        if (!isfinite(x[i])) {
            if (!w->bad)
                fail(&w->e, "%s: not a finite number", what);
            w->bad = 2;
        } else if (json_object_array_add(a, jdbl(x[i])) < 0) {
            w->bad = 1;
        }
    }
    return a;
}

static json_object *
jepoch(enc *w, const char *what, sc_epoch t)
{
    json_object *a = json_object_new_array_ext(2);
    if (!(t.f >= 0.0 && t.f < 1.0)) {
        if (!w->bad)
            fail(&w->e, "%s: the fraction of the second must lie in [0, 1)", what);
        w->bad = 2;
    }
    if (a && (json_object_array_add(a, json_object_new_int64(t.s)) < 0 ||
              json_object_array_add(a, jdbl(t.f)) < 0))
        w->bad = 1;
    return a;
}

static json_object *
envelope(enc *w, int kind, const char *radar, const char *source, long revision)
{
    json_object *o = json_object_new_object();
    if (!o)
        return NULL;
    put(w, o, "schema", json_object_new_string(NETMSG_SCHEMA));
    put(w, o, "version", json_object_new_int(NETMSG_VERSION));
    put(w, o, "kind", json_object_new_string(kind_names[kind]));
    put(w, o, "radar", json_object_new_string(radar));
    if (revision >= 0)
        put(w, o, "revision", json_object_new_int64(revision));
    if (source && source[0])
        put(w, o, "source", json_object_new_string(source));
    return o;
}

/* the text of o, malloc'd; o released */
static int
finish(enc *w, json_object *o, char **text, size_t *len)
{
    const char *s;
    size_t k = 0;
    *text = NULL;
    *len = 0;
    if (!o || w->bad) {
        json_object_put(o);
        return w->bad == 2 ? -1 : fail(&w->e, "out of memory");
    }
    s = json_object_to_json_string_length(o, JSON_C_TO_STRING_PLAIN |
                                          JSON_C_TO_STRING_NOSLASHESCAPE, &k);
    if (!s || !(*text = malloc(k + 1))) {
        json_object_put(o);
        return fail(&w->e, "out of memory");
    }
    memcpy(*text, s, k + 1);
    *len = k;
    json_object_put(o);
    return 0;
}

static int
check_ids(ectx *e, const char *radar, const char *other, const char *what)
{
    if (!netmsg_id_ok(radar))
        return fail(e, "radar: '%.*s' is no id (1-%d characters A-Z a-z 0-9 _ . -)",
                    NETMSG_ID_MAX, radar ? radar : "", NETMSG_ID_MAX - 1);
    if (what && !netmsg_id_ok(other))
        return fail(e, "%s: '%.*s' is no id (1-%d characters A-Z a-z 0-9 _ . -)", what,
                    NETMSG_ID_MAX, other ? other : "", NETMSG_ID_MAX - 1);
    return 0;
}

/* the checks the decoder makes on a pass's points */
static int
check_points(ectx *e, const netmsg_pass *p)
{
    int i, k;
    if (p->n < 1 || p->n > NETMSG_MAX_POINTS || !p->obs || !p->sigma)
        return fail(e, "points: expected 1..%d points, got %d", NETMSG_MAX_POINTS, p->n);
    for (i = 0; i < p->n; i++) {
        if (i > 0 && sc_time_diff(p->obs[i].t, p->obs[i - 1].t) < 0.0)
            return fail(e, "points: point %d is earlier than point %d (not in time order)",
                        i + 1, i);
        for (k = 0; k < 3; k++)
            if (!(p->sigma[i][k] > 0.0) || !isfinite(p->sigma[i][k]))
                return fail(e, "points: point %d: %s must be a finite number > 0", i + 1,
                            point_fields[PF_SR + k]);
    }
    return 0;
}

static json_object *
point_row(enc *w, const netmsg_pass *p, int i)
{
    json_object *a = json_object_new_array_ext(PF_N);
    const sc_obs *o = &p->obs[i];
    double v[12];
    int k, m = 0;
    if (!a)
        return NULL;
    if (!(o->t.f >= 0.0 && o->t.f < 1.0)) {
        if (!w->bad)
            fail(&w->e, "points: point %d: the fraction of the second must lie in [0, 1)", i + 1);
        w->bad = 2;
    }
    if (json_object_array_add(a, json_object_new_int64(o->t.s)) < 0)
        w->bad = 1;
    v[m++] = o->t.f;
    v[m++] = o->range_m;
    v[m++] = o->az_rad;
    v[m++] = o->el_rad;
    for (k = 0; k < m; k++)
        if (!isfinite(v[k]) && !w->bad)
            w->bad = 2, fail(&w->e, "points: point %d: not a finite number", i + 1);
    for (k = 0; k < m; k++)
        if (json_object_array_add(a, jdbl(v[k])) < 0)
            w->bad = 1;
    if (json_object_array_add(a, json_object_new_int64((int64_t)o->flags)) < 0)
        w->bad = 1;
    m = 0;
    for (k = 0; k < 3; k++)
        v[m++] = p->sigma[i][k];
    if (p->refr)
        v[m++] = p->refr[i][0], v[m++] = p->refr[i][1];
    if (p->refr_de)
        v[m++] = p->refr_de[i][0], v[m++] = p->refr_de[i][1];
    for (k = 0; k < m; k++) {
        if (!isfinite(v[k])) {
            if (!w->bad)
                fail(&w->e, "points: point %d: not a finite number", i + 1);
            w->bad = 2;
        } else if (json_object_array_add(a, jdbl(v[k])) < 0) {
            w->bad = 1;
        }
    }
    return a;
}

static void
put_points(enc *w, json_object *o, const netmsg_pass *p)
{
    json_object *f = json_object_new_array_ext(PF_N), *pts;
    int k, i;
    for (k = 0; f && k < PF_N; k++) {
        if ((k == PF_REFR_D || k == PF_REFR_B) && !p->refr)
            continue;
        if ((k == PF_DDE || k == PF_DBE) && !p->refr_de)
            continue;
        if (json_object_array_add(f, json_object_new_string(point_fields[k])) < 0)
            w->bad = 1;
    }
    put(w, o, "point_fields", f);
    pts = json_object_new_array_ext(p->n);
    for (i = 0; pts && i < p->n && !w->bad; i++)
        if (json_object_array_add(pts, point_row(w, p, i)) < 0)
            w->bad = 1;
    put(w, o, "points", pts);
}

static json_object *term_map(enc *w, const double *x, int positive_only);

int
netmsg_encode_pass(const netmsg_pass *p, char **text, size_t *len, char *why, size_t n)
{
    enc w = {{why, n}, 0};
    json_object *o, *x;
    int k;
    *text = NULL;
    *len = 0;
    if (check_ids(&w.e, p->radar, p->pass_id, "pass_id") < 0 ||
        check_ids(&w.e, p->radar, p->target, "target") < 0 || check_points(&w.e, p) < 0)
        return -1;
    if (p->revision < 0)
        return fail(&w.e, "revision: must be >= 0");
    if (!(o = envelope(&w, NETMSG_KIND_PASS, p->radar, p->source, p->revision)))
        return fail(&w.e, "out of memory");
    put(&w, o, "pass_id", json_object_new_string(p->pass_id));
    put(&w, o, "target", json_object_new_string(p->target));
    put(&w, o, "t_start", jepoch(&w, "t_start", p->t_start));
    put(&w, o, "t_end", jepoch(&w, "t_end", p->t_end));
    put_dbl(&w, o, "max_el_rad", p->max_el_rad);
    put(&w, o, "link_only", json_object_new_boolean(p->link_only != 0));
    x = json_object_new_object();
    if (x) {
        put_dbl(&w, x, "range_m", p->c[0]);
        put_dbl(&w, x, "azimuth_rad", p->c[1]);
        put_dbl(&w, x, "elevation_rad", p->c[2]);
        put_dbl(&w, x, "time_s", p->c[3]);
    }
    put(&w, o, "correction_in_force", x);
    for (k = 0; k < SC_CT_N && (p->pm[k] == 0.0 || netmsg_pm_term(k)); k++)
        ;
    if (k < SC_CT_N)
        return json_object_put(o), fail(&w.e, "pointing_in_force: %s is no pointing term",
                                        sc_camp_term_name(k));
    for (k = 0; k < SC_CT_N && p->pm[k] == 0.0; k++)
        ;
    if (k < SC_CT_N)
        put(&w, o, "pointing_in_force", term_map(&w, p->pm, 0));
    put_dbl(&w, o, "e0_prep_rad", p->e0_prep_rad);
    if (p->have_met && (x = json_object_new_object())) {
        put_dbl(&w, x, "pressure_hpa", p->met[0]);
        put_dbl(&w, x, "temperature_c", p->met[1]);
        put_dbl(&w, x, "humidity_pct", p->met[2]);
        put(&w, o, "meteorology", x);
    }
    if (p->have_eop && (x = json_object_new_object())) {
        put(&w, x, "t", jepoch(&w, "eop.t", p->eop_t));
        put_dbl(&w, x, "dut1_s", p->dut1_s);
        put_dbl(&w, x, "xp_rad", p->xp_rad);
        put_dbl(&w, x, "yp_rad", p->yp_rad);
        put(&w, o, "eop", x);
    }
    put_points(&w, o, p);
    return finish(&w, o, text, len);
}

static json_object *
term_map(enc *w, const double *x, int positive_only)
{
    json_object *m = json_object_new_object();
    int k;
    for (k = 0; m && k < SC_CT_N; k++)
        if (positive_only ? x[k] > 0.0 : x[k] != 0.0)
            put_dbl(w, m, sc_camp_term_name(k), x[k]);
    return m;
}

int
netmsg_encode_radar(const netmsg_radar *r, char **text, size_t *len, char *why, size_t n)
{
    enc w = {{why, n}, 0};
    json_object *o, *x;
    int k;
    *text = NULL;
    *len = 0;
    if (check_ids(&w.e, r->radar, NULL, NULL) < 0)
        return -1;
    if (!(fabs(r->lat_deg) <= 90.0 && fabs(r->lon_deg) <= 360.0 && fabs(r->h_m) < 1e5))
        return fail(&w.e, "site: latitude, longitude or height out of range");
    for (k = 0; k < 3; k++)
        if (!(r->sigma[k] > 0.0) || !isfinite(r->sigma[k]))
            return fail(&w.e, "sigma: every sample sigma must be a finite number > 0");
    if (r->tag_ref < 0 || r->tag_ref > 2 || r->revision < 0)
        return fail(&w.e, "tag or revision out of range");
    if (!(o = envelope(&w, NETMSG_KIND_RADAR, r->radar, r->source, r->revision)))
        return fail(&w.e, "out of memory");
    if ((x = json_object_new_object())) {
        put_dbl(&w, x, "lat_deg", r->lat_deg);
        put_dbl(&w, x, "lon_deg", r->lon_deg);
        put_dbl(&w, x, "h_m", r->h_m);
    }
    put(&w, o, "site", x);
    put(&w, o, "reference", json_object_new_boolean(r->reference != 0));
    x = json_object_new_array();
    for (k = 0; x && k < SC_CT_N; k++)
        if (r->estimate & SC_CT_BIT(k))
            if (json_object_array_add(x, json_object_new_string(sc_camp_term_name(k))) < 0)
                w.bad = 1;
    put(&w, o, "estimate", x);
    put(&w, o, "values", term_map(&w, r->value, 0));
    put(&w, o, "priors", term_map(&w, r->prior_sigma, 1));
    put(&w, o, "considers", term_map(&w, r->consider_sigma, 1));
    put(&w, o, "sigma", jdbls(&w, "sigma", r->sigma, 3));
    put(&w, o, "tag", json_object_new_string(tag_names[r->tag_ref]));
    return finish(&w, o, text, len);
}

int
netmsg_encode_corr(const netmsg_corr *c, char **text, size_t *len, char *why, size_t n)
{
    enc w = {{why, n}, 0};
    json_object *o, *x, *t;
    int k;
    *text = NULL;
    *len = 0;
    if (check_ids(&w.e, c->radar, c->solution, "solution") < 0)
        return -1;
    if (c->reference[0] && !netmsg_id_ok(c->reference))
        return fail(&w.e, "reference: '%.*s' is no id", NETMSG_ID_MAX, c->reference);
    if (c->n_pass_ids < 0 || c->n_pass_ids > NETMSG_MAX_PASS_IDS ||
        (c->n_pass_ids > 0 && !c->pass_ids))
        return fail(&w.e, "pass_ids: expected 0..%d ids", NETMSG_MAX_PASS_IDS);
    for (k = 0; k < c->n_pass_ids; k++)
        if (!netmsg_id_ok(c->pass_ids[k]))
            return fail(&w.e, "pass_ids: id %d is no id", k + 1);
    for (k = 0; k < SC_CT_N; k++)
        if (c->term[k].status < 0 || c->term[k].status > SC_CAMP_REFERENCE)
            return fail(&w.e, "terms: %s: status out of range", sc_camp_term_name(k));
    if (!(o = envelope(&w, NETMSG_KIND_CORR, c->radar, c->source, -1)))
        return fail(&w.e, "out of memory");
    put(&w, o, "solution", json_object_new_string(c->solution));
    put(&w, o, "reference", json_object_new_string(c->reference));
    put(&w, o, "status", json_object_new_int(c->status));
    put(&w, o, "converged", json_object_new_boolean(c->converged != 0));
    put(&w, o, "iterations", json_object_new_int(c->iterations));
    put(&w, o, "n_radars", json_object_new_int(c->n_radars));
    put(&w, o, "n_passes_total", json_object_new_int(c->n_passes_total));
    put(&w, o, "n_clusters", json_object_new_int(c->n_clusters));
    put_dbl(&w, o, "sigma0_sq", c->sigma0_sq);
    x = json_object_new_object();
    for (k = 0; x && k < SC_CT_N; k++) {
        if (!(t = json_object_new_object())) {
            w.bad = 1;
            break;
        }
        put_dbl(&w, t, "value", c->term[k].value);
        put_dbl(&w, t, "sigma", c->term[k].sigma);
        put_dbl(&w, t, "sigma_consider", c->term[k].sigma_consider);
        put(&w, t, "status", json_object_new_string(status_names[c->term[k].status]));
        put(&w, x, sc_camp_term_name(k), t);
    }
    put(&w, o, "terms", x);
    x = json_object_new_array_ext(c->n_pass_ids > 0 ? c->n_pass_ids : 1);
    for (k = 0; x && k < c->n_pass_ids; k++)
        if (json_object_array_add(x, json_object_new_string(c->pass_ids[k])) < 0)
            w.bad = 1;
    put(&w, o, "pass_ids", x);
    return finish(&w, o, text, len);
}

/* ---- decoding --------------------------------------------------------------- */

static const char *
type_name(json_type t)
{
    switch (t) {
    case json_type_null: return "null";
    case json_type_boolean: return "a boolean";
    case json_type_double: case json_type_int: return "a number";
    case json_type_object: return "an object";
    case json_type_array: return "an array";
    case json_type_string: return "a string";
    default: return "something else";
    }
}

/* member key of o of type want (json_type_double: int or double); NULL
 * when absent and optional; -1 through *bad otherwise */
static json_object *
member(ectx *e, json_object *o, const char *key, json_type want, int required, int *bad)
{
    json_object *v = NULL;
    json_type t;
    if (*bad)
        return NULL;
    if (!json_object_object_get_ex(o, key, &v) || !v) {
        if (required)
            *bad = fail(e, "%s: missing", key);
        return NULL;
    }
    t = json_object_get_type(v);
    if (t == want || (want == json_type_double && t == json_type_int))
        return v;
    *bad = fail(e, "%s: expected %s, got %s", key,
                want == json_type_double ? "a number" : type_name(want), type_name(t));
    return NULL;
}

static int
num_of(ectx *e, json_object *v, const char *what, double *x)
{
    *x = json_object_get_double(v);
    if (!isfinite(*x))
        return fail(e, "%s: not a finite number", what);
    return 0;
}

static void
get_dbl(ectx *e, json_object *o, const char *key, double *x, int required, int *bad)
{
    json_object *v = member(e, o, key, json_type_double, required, bad);
    if (v && num_of(e, v, key, x) < 0)
        *bad = -1;
}

/* an integer in [lo, hi] */
static int
int_of(ectx *e, json_object *v, const char *what, int64_t lo, int64_t hi, int64_t *x)
{
    if (json_object_get_type(v) != json_type_int)
        return fail(e, "%s: expected an integer, got %s", what,
                    type_name(json_object_get_type(v)));
    /* json-c clamps what lies beyond int64 to its limits: refused here */
    *x = json_object_get_int64(v);
    if (*x < lo || *x > hi || *x == INT64_MAX || *x == INT64_MIN)
        return fail(e, "%s: expected an integer in [%lld, %lld]", what, (long long)lo,
                    (long long)hi);
    return 0;
}

static void
get_int(ectx *e, json_object *o, const char *key, int64_t lo, int64_t hi, int64_t *x,
        int required, int *bad)
{
    json_object *v = NULL;
    if (*bad)
        return;
    if (!json_object_object_get_ex(o, key, &v) || !v) {
        if (required)
            *bad = fail(e, "%s: missing", key);
        return;
    }
    if (int_of(e, v, key, lo, hi, x) < 0)
        *bad = -1;
}

static void
get_bool(ectx *e, json_object *o, const char *key, int *x, int required, int *bad)
{
    json_object *v = member(e, o, key, json_type_boolean, required, bad);
    if (v)
        *x = json_object_get_boolean(v) ? 1 : 0;
}

/* a string into buf[size]; id: it must be an id ("" allowed when !id and
 * optional) */
static void
get_str(ectx *e, json_object *o, const char *key, char *buf, size_t size, int id,
        int required, int *bad)
{
    json_object *v = member(e, o, key, json_type_string, required, bad);
    const char *s;
    size_t len;
    if (!v)
        return;
    s = json_object_get_string(v);
    len = (size_t)json_object_get_string_len(v);
    if (len >= size || memchr(s, 0, len)) {
        *bad = fail(e, "%s: longer than %zu characters or holding a NUL", key, size - 1);
        return;
    }
    if (id && !(len == 0 && id == 2) && !netmsg_id_ok(s)) {
        *bad = fail(e, "%s: '%.*s' is no id (1-%d characters A-Z a-z 0-9 _ . -)", key,
                    NETMSG_ID_MAX, s, NETMSG_ID_MAX - 1);
        return;
    }
    memcpy(buf, s, len + 1);
}

static int
epoch_of(ectx *e, json_object *v, const char *what, sc_epoch *t)
{
    int64_t s;
    double f;
    if (json_object_get_type(v) != json_type_array || json_object_array_length(v) != 2)
        return fail(e, "%s: expected [TAI seconds, fraction]", what);
    if (int_of(e, json_object_array_get_idx(v, 0), what, -(INT64_C(1) << 40),
               INT64_C(1) << 40, &s) < 0)
        return -1;
    if (json_object_get_type(json_object_array_get_idx(v, 1)) != json_type_double &&
        json_object_get_type(json_object_array_get_idx(v, 1)) != json_type_int)
        return fail(e, "%s: the fraction is not a number", what);
    if (num_of(e, json_object_array_get_idx(v, 1), what, &f) < 0)
        return -1;
    if (!(f >= 0.0 && f < 1.0))
        return fail(e, "%s: the fraction of the second must lie in [0, 1)", what);
    t->s = s;
    t->f = f;
    return 0;
}

static void
get_epoch(ectx *e, json_object *o, const char *key, sc_epoch *t, int *bad)
{
    json_object *v = member(e, o, key, json_type_array, 1, bad);
    if (v && epoch_of(e, v, key, t) < 0)
        *bad = -1;
}

/* buf[len] as one JSON object with a valid envelope; the kind in *kind */
static json_object *
parse_envelope(ectx *e, const char *buf, size_t len, int *kind)
{
    json_tokener *tok;
    json_object *o, *v;
    enum json_tokener_error err;
    int64_t ver = 0;
    int bad = 0, k;
    char s[32] = "";
    *kind = NETMSG_KIND_NONE;
    if (!buf || len == 0)
        return fail(e, "empty message"), NULL;
    if (len > (size_t)INT_MAX)
        return fail(e, "message too long (%zu bytes)", len), NULL;
    if (memchr(buf, 0, len))
        return fail(e, "not JSON: a NUL byte at byte %zu", (size_t)((const char *)memchr(buf, 0, len) - buf)), NULL;
    if (!(tok = json_tokener_new_ex(NETMSG_MAX_DEPTH)))
        return fail(e, "out of memory"), NULL;
    json_tokener_set_flags(tok, JSON_TOKENER_STRICT | JSON_TOKENER_ALLOW_TRAILING_CHARS);
    o = json_tokener_parse_ex(tok, buf, (int)len);
    err = json_tokener_get_error(tok);
    if (!o || err != json_tokener_success) {
        if (err == json_tokener_continue || err == json_tokener_success)
            fail(e, "not JSON: truncated (the message ends inside a value, %zu bytes)", len);
        else
            fail(e, "not JSON: %s at byte %zu", json_tokener_error_desc(err),
                 json_tokener_get_parse_end(tok));
        json_object_put(o);
        json_tokener_free(tok);
        return NULL;
    }
    if (json_tokener_get_parse_end(tok) != len) {
        size_t at = json_tokener_get_parse_end(tok);
        json_tokener_free(tok);
        json_object_put(o);
        return fail(e, "not JSON: something after the value at byte %zu", at), NULL;
    }
    json_tokener_free(tok);
    if (json_object_get_type(o) != json_type_object) {
        fail(e, "expected a JSON object, got %s", type_name(json_object_get_type(o)));
        json_object_put(o);
        return NULL;
    }
    get_str(e, o, "schema", s, sizeof s, 0, 1, &bad);
    if (!bad && strcmp(s, NETMSG_SCHEMA))
        bad = fail(e, "schema: '%s' is not " NETMSG_SCHEMA, s);
    get_int(e, o, "version", 1, INT_MAX, &ver, 1, &bad);
    if (!bad && ver > NETMSG_VERSION)
        bad = fail(e, "schema version %lld is newer than this reader's (%d): refused",
                   (long long)ver, NETMSG_VERSION);
    v = member(e, o, "kind", json_type_string, 1, &bad);
    if (!bad) {
        for (k = 1; k <= NETMSG_KIND_CORR && strcmp(json_object_get_string(v), kind_names[k]);
             k++)
            ;
        if (k > NETMSG_KIND_CORR)
            bad = fail(e, "kind: unknown kind '%.32s'", json_object_get_string(v));
        else
            *kind = k;
    }
    if (bad) {
        *kind = NETMSG_KIND_NONE;
        json_object_put(o);
        return NULL;
    }
    return o;
}

static json_object *
parse_kind(ectx *e, const char *buf, size_t len, int want)
{
    int kind;
    json_object *o = parse_envelope(e, buf, len, &kind);
    if (o && kind != want) {
        fail(e, "kind: expected '%s', got '%s'", kind_names[want], kind_names[kind]);
        json_object_put(o);
        return NULL;
    }
    return o;
}

int
netmsg_kind(const char *buf, size_t len, char *why, size_t n)
{
    ectx e = {why, n};
    int kind;
    json_object_put(parse_envelope(&e, buf, len, &kind));
    return kind;
}

int
netmsg_topic(const char *buf, size_t len, const char *prefix, char *topic, size_t n,
             int *retain, char *why, size_t wn)
{
    ectx e = {why, wn};
    char radar[NETMSG_ID_MAX] = "", id[NETMSG_ID_MAX] = "";
    int kind, bad = 0, k;
    json_object *o = parse_envelope(&e, buf, len, &kind);
    if (!o)
        return -1;
    get_str(&e, o, "radar", radar, sizeof radar, 1, 1, &bad);
    if (kind == NETMSG_KIND_PASS)
        get_str(&e, o, "pass_id", id, sizeof id, 1, 1, &bad);
    json_object_put(o);
    if (bad)
        return -1;
    *retain = kind != NETMSG_KIND_PASS;
    k = kind == NETMSG_KIND_PASS ? snprintf(topic, n, "%s/%s/pass/%s", prefix, radar, id)
        : snprintf(topic, n, "%s/%s/%s", prefix, radar, kind == NETMSG_KIND_RADAR ? "desc" : "corr");
    return k > 0 && (size_t)k < n ? 0 : fail(&e, "topic longer than %zu characters", n - 1);
}

/* "point_fields" -> col[PF_*] (-1 absent); the row length in *nf */
static int
point_columns(ectx *e, json_object *f, int col[PF_N], int *nf)
{
    int i, k, n = (int)json_object_array_length(f);
    for (k = 0; k < PF_N; k++)
        col[k] = -1;
    if (n < PF_REQUIRED || n > 64)
        return fail(e, "point_fields: expected %d..64 names, got %d", PF_REQUIRED, n);
    for (i = 0; i < n; i++) {
        json_object *s = json_object_array_get_idx(f, (size_t)i);
        if (json_object_get_type(s) != json_type_string)
            return fail(e, "point_fields: item %d is not a string", i + 1);
        for (k = 0; k < PF_N && strcmp(json_object_get_string(s), point_fields[k]); k++)
            ;
        if (k < PF_N) {
            if (col[k] >= 0)
                return fail(e, "point_fields: '%s' twice", point_fields[k]);
            col[k] = i;
        }
    }
    for (k = 0; k < PF_REQUIRED; k++)
        if (col[k] < 0)
            return fail(e, "point_fields: '%s' missing", point_fields[k]);
    if ((col[PF_REFR_D] < 0) != (col[PF_REFR_B] < 0) || (col[PF_DDE] < 0) != (col[PF_DBE] < 0))
        return fail(e, "point_fields: a refraction column without its pair");
    *nf = n;
    return 0;
}

static int
point_of(ectx *e, json_object *row, const int col[PF_N], int nf, int i, netmsg_pass *p)
{
    double v[PF_N];
    int64_t s, flags;
    int k;
    if (json_object_get_type(row) != json_type_array || (int)json_object_array_length(row) != nf)
        return fail(e, "points: point %d: expected an array of %d values", i + 1, nf);
    if (int_of(e, json_object_array_get_idx(row, (size_t)col[PF_TAI_S]), "points: tai_s",
               -(INT64_C(1) << 40), INT64_C(1) << 40, &s) < 0 ||
        int_of(e, json_object_array_get_idx(row, (size_t)col[PF_FLAGS]), "points: flags", 0,
               0xffffffffLL, &flags) < 0)
        return fail(e, "points: point %d: tai_s and flags must be integers (flags 0..2^32-1)",
                    i + 1);
    for (k = PF_TAI_F; k < PF_N; k++) {
        json_object *x;
        json_type t;
        if (k == PF_FLAGS || col[k] < 0)
            continue;
        x = json_object_array_get_idx(row, (size_t)col[k]);
        t = json_object_get_type(x);
        if ((t != json_type_double && t != json_type_int) || !isfinite(v[k] = json_object_get_double(x)))
            return fail(e, "points: point %d: %s is not a finite number", i + 1, point_fields[k]);
    }
    if (!(v[PF_TAI_F] >= 0.0 && v[PF_TAI_F] < 1.0))
        return fail(e, "points: point %d: tai_f must lie in [0, 1)", i + 1);
    p->obs[i].t.s = s;
    p->obs[i].t.f = v[PF_TAI_F];
    p->obs[i].range_m = v[PF_RANGE];
    p->obs[i].az_rad = v[PF_AZ];
    p->obs[i].el_rad = v[PF_EL];
    p->obs[i].flags = (unsigned)flags;
    for (k = 0; k < 3; k++)
        p->sigma[i][k] = v[PF_SR + k];
    if (p->refr)
        p->refr[i][0] = v[PF_REFR_D], p->refr[i][1] = v[PF_REFR_B];
    if (p->refr_de)
        p->refr_de[i][0] = v[PF_DDE], p->refr_de[i][1] = v[PF_DBE];
    return 0;
}

static int
get_points(ectx *e, json_object *o, netmsg_pass *p)
{
    int bad = 0, col[PF_N], nf = 0, i;
    json_object *f = member(e, o, "point_fields", json_type_array, 1, &bad);
    json_object *pts = member(e, o, "points", json_type_array, 1, &bad);
    size_t n;
    if (bad || point_columns(e, f, col, &nf) < 0)
        return -1;
    n = json_object_array_length(pts);
    if (n < 1 || n > NETMSG_MAX_POINTS)
        return fail(e, "points: expected 1..%d points, got %zu", NETMSG_MAX_POINTS, n);
    p->n = (int)n;
    p->obs = malloc(n * sizeof *p->obs);
    p->sigma = malloc(n * sizeof *p->sigma);
    if (col[PF_REFR_D] >= 0)
        p->refr = malloc(n * sizeof *p->refr);
    if (col[PF_DDE] >= 0)
        p->refr_de = malloc(n * sizeof *p->refr_de);
    if (!p->obs || !p->sigma || (col[PF_REFR_D] >= 0 && !p->refr) ||
        (col[PF_DDE] >= 0 && !p->refr_de))
        return fail(e, "out of memory");
    for (i = 0; i < p->n; i++)
        if (point_of(e, json_object_array_get_idx(pts, (size_t)i), col, nf, i, p) < 0)
            return -1;
    return check_points(e, p);
}

static void
get_corr_in_force(ectx *e, json_object *o, netmsg_pass *p, int *bad)
{
    static const char *const keys[SC_WB_N] = {"range_m", "azimuth_rad", "elevation_rad",
                                              "time_s"};
    json_object *x = member(e, o, "correction_in_force", json_type_object, 1, bad);
    int k;
    for (k = 0; x && k < SC_WB_N; k++)
        get_dbl(e, x, keys[k], &p->c[k], 1, bad);
}

static void get_term_map(ectx *e, json_object *o, const char *key, double *x, int positive,
                         int *bad);

static void
get_pm_in_force(ectx *e, json_object *o, netmsg_pass *p, int *bad)
{
    int k;
    get_term_map(e, o, "pointing_in_force", p->pm, 0, bad);
    for (k = 0; !*bad && k < SC_CT_N; k++)
        if (p->pm[k] != 0.0 && !netmsg_pm_term(k))
            *bad = fail(e, "pointing_in_force: %s is no pointing term (CA NPAE TN TE TF RS "
                        "ACEC ACES)", sc_camp_term_name(k));
}

static void
get_met_eop(ectx *e, json_object *o, netmsg_pass *p, int *bad)
{
    json_object *x = member(e, o, "meteorology", json_type_object, 0, bad);
    if (x) {
        get_dbl(e, x, "pressure_hpa", &p->met[0], 1, bad);
        get_dbl(e, x, "temperature_c", &p->met[1], 1, bad);
        get_dbl(e, x, "humidity_pct", &p->met[2], 1, bad);
        p->have_met = 1;
    }
    x = member(e, o, "eop", json_type_object, 0, bad);
    if (x) {
        get_epoch(e, x, "t", &p->eop_t, bad);
        get_dbl(e, x, "dut1_s", &p->dut1_s, 1, bad);
        get_dbl(e, x, "xp_rad", &p->xp_rad, 1, bad);
        get_dbl(e, x, "yp_rad", &p->yp_rad, 1, bad);
        p->have_eop = 1;
    }
}

int
netmsg_decode_pass(const char *buf, size_t len, netmsg_pass *p, char *why, size_t n)
{
    ectx e = {why, n};
    json_object *o;
    int64_t rev = 0;
    int bad = 0;
    memset(p, 0, sizeof *p);
    if (!(o = parse_kind(&e, buf, len, NETMSG_KIND_PASS)))
        return -1;
    get_str(&e, o, "radar", p->radar, sizeof p->radar, 1, 1, &bad);
    get_str(&e, o, "pass_id", p->pass_id, sizeof p->pass_id, 1, 1, &bad);
    get_str(&e, o, "target", p->target, sizeof p->target, 1, 1, &bad);
    get_int(&e, o, "revision", 0, NETMSG_MAX_REVISION, &rev, 0, &bad);
    p->revision = (long)rev;
    get_str(&e, o, "source", p->source, sizeof p->source, 0, 0, &bad);
    get_epoch(&e, o, "t_start", &p->t_start, &bad);
    get_epoch(&e, o, "t_end", &p->t_end, &bad);
    get_dbl(&e, o, "max_el_rad", &p->max_el_rad, 1, &bad);
    get_bool(&e, o, "link_only", &p->link_only, 0, &bad);
    get_corr_in_force(&e, o, p, &bad);
    get_pm_in_force(&e, o, p, &bad);
    get_dbl(&e, o, "e0_prep_rad", &p->e0_prep_rad, 1, &bad);
    get_met_eop(&e, o, p, &bad);
    if (!bad && sc_time_diff(p->t_end, p->t_start) < 0.0)
        bad = fail(&e, "t_end: before t_start");
    if (!bad && get_points(&e, o, p) < 0)
        bad = -1;
    json_object_put(o);
    if (bad) {
        netmsg_pass_free(p);
        return -1;
    }
    return 0;
}

static int
term_of(const char *name)
{
    int k;
    for (k = 0; k < SC_CT_N; k++)
        if (!strcmp(name, sc_camp_term_name(k)))
            return k;
    return -1;
}

/* {"TERM": number, ...} into x[]; positive: each > 0 */
static void
get_term_map(ectx *e, json_object *o, const char *key, double *x, int positive, int *bad)
{
    json_object *m = member(e, o, key, json_type_object, 0, bad);
    if (!m)
        return;
    json_object_object_foreach(m, name, v) {
        int k = term_of(name);
        if (*bad)
            return;
        if (k < 0) {
            *bad = fail(e, "%s: unknown term '%.16s'", key, name);
            return;
        }
        if ((json_object_get_type(v) != json_type_double && json_object_get_type(v) != json_type_int) ||
            num_of(e, v, key, &x[k]) < 0 || (positive && !(x[k] > 0.0))) {
            *bad = fail(e, "%s: %s: expected a finite number%s", key, name, positive ? " > 0" : "");
            return;
        }
    }
}

static void
get_estimate(ectx *e, json_object *o, netmsg_radar *r, int *bad)
{
    json_object *a = member(e, o, "estimate", json_type_array, 1, bad);
    size_t i, n;
    if (!a)
        return;
    n = json_object_array_length(a);
    r->estimate = 0;
    for (i = 0; i < n; i++) {
        json_object *s = json_object_array_get_idx(a, i);
        int k = json_object_get_type(s) == json_type_string ? term_of(json_object_get_string(s)) : -1;
        if (k < 0) {
            *bad = fail(e, "estimate: item %zu is no term name (R0 IA IE CA NPAE TN TE TF RS "
                        "ACEC ACES KR DT)", i + 1);
            return;
        }
        r->estimate |= SC_CT_BIT(k);
    }
}

static void
get_radar_body(ectx *e, json_object *o, netmsg_radar *r, int *bad)
{
    json_object *x = member(e, o, "site", json_type_object, 1, bad), *s;
    char tag[16] = "receive";
    int k;
    if (x) {
        get_dbl(e, x, "lat_deg", &r->lat_deg, 1, bad);
        get_dbl(e, x, "lon_deg", &r->lon_deg, 1, bad);
        get_dbl(e, x, "h_m", &r->h_m, 1, bad);
    }
    if (!*bad && !(fabs(r->lat_deg) <= 90.0 && fabs(r->lon_deg) <= 360.0 && fabs(r->h_m) < 1e5))
        *bad = fail(e, "site: latitude, longitude or height out of range");
    get_bool(e, o, "reference", &r->reference, 1, bad);
    get_estimate(e, o, r, bad);
    get_term_map(e, o, "values", r->value, 0, bad);
    get_term_map(e, o, "priors", r->prior_sigma, 1, bad);
    get_term_map(e, o, "considers", r->consider_sigma, 1, bad);
    if ((s = member(e, o, "sigma", json_type_array, 0, bad))) {
        if (json_object_array_length(s) != 3)
            *bad = fail(e, "sigma: expected [range m, azimuth rad, elevation rad]");
        for (k = 0; !*bad && k < 3; k++) {
            json_object *v = json_object_array_get_idx(s, (size_t)k);
            json_type t = json_object_get_type(v);
            if ((t != json_type_double && t != json_type_int) || num_of(e, v, "sigma", &r->sigma[k]) < 0 ||
                !(r->sigma[k] > 0.0))
                *bad = fail(e, "sigma: every sample sigma must be a finite number > 0");
        }
    }
    get_str(e, o, "tag", tag, sizeof tag, 0, 0, bad);
    for (k = 0; !*bad && k < 3 && strcmp(tag, tag_names[k]); k++)
        ;
    if (!*bad && k == 3)
        *bad = fail(e, "tag: expected receive, transmit or bounce, got '%s'", tag);
    r->tag_ref = k;
}

int
netmsg_decode_radar(const char *buf, size_t len, netmsg_radar *r, char *why, size_t n)
{
    ectx e = {why, n};
    json_object *o;
    int64_t rev = 0;
    int bad = 0;
    netmsg_radar_defaults(r);
    if (!(o = parse_kind(&e, buf, len, NETMSG_KIND_RADAR))) {
        memset(r, 0, sizeof *r);
        return -1;
    }
    get_str(&e, o, "radar", r->radar, sizeof r->radar, 1, 1, &bad);
    get_int(&e, o, "revision", 0, NETMSG_MAX_REVISION, &rev, 0, &bad);
    r->revision = (long)rev;
    get_str(&e, o, "source", r->source, sizeof r->source, 0, 0, &bad);
    get_radar_body(&e, o, r, &bad);
    json_object_put(o);
    if (bad) {
        memset(r, 0, sizeof *r);
        return -1;
    }
    return 0;
}

static void
get_terms(ectx *e, json_object *o, netmsg_corr *c, int *bad)
{
    json_object *m = member(e, o, "terms", json_type_object, 1, bad);
    char st[24];
    int k, s;
    for (k = 0; m && k < SC_CT_N && !*bad; k++) {
        json_object *t = member(e, m, sc_camp_term_name(k), json_type_object, 1, bad);
        if (!t)
            return;
        get_dbl(e, t, "value", &c->term[k].value, 1, bad);
        get_dbl(e, t, "sigma", &c->term[k].sigma, 1, bad);
        get_dbl(e, t, "sigma_consider", &c->term[k].sigma_consider, 1, bad);
        st[0] = '\0';
        get_str(e, t, "status", st, sizeof st, 0, 1, bad);
        for (s = 0; !*bad && s <= SC_CAMP_REFERENCE && strcmp(st, status_names[s]); s++)
            ;
        if (!*bad && s > SC_CAMP_REFERENCE)
            *bad = fail(e, "terms: %s: unknown status '%s'", sc_camp_term_name(k), st);
        c->term[k].status = s;
    }
}

static void
get_pass_ids(ectx *e, json_object *o, netmsg_corr *c, int *bad)
{
    json_object *a = member(e, o, "pass_ids", json_type_array, 1, bad);
    size_t i, n;
    if (!a)
        return;
    n = json_object_array_length(a);
    if (n > NETMSG_MAX_PASS_IDS) {
        *bad = fail(e, "pass_ids: more than %d", NETMSG_MAX_PASS_IDS);
        return;
    }
    if (n && !(c->pass_ids = malloc(n * sizeof *c->pass_ids))) {
        *bad = fail(e, "out of memory");
        return;
    }
    for (i = 0; i < n; i++) {
        json_object *s = json_object_array_get_idx(a, i);
        if (json_object_get_type(s) != json_type_string || !netmsg_id_ok(json_object_get_string(s))) {
            *bad = fail(e, "pass_ids: item %zu is no id", i + 1);
            return;
        }
        strcpy(c->pass_ids[i], json_object_get_string(s));
        c->n_pass_ids = (int)i + 1;
    }
}

int
netmsg_decode_corr(const char *buf, size_t len, netmsg_corr *c, char *why, size_t n)
{
    ectx e = {why, n};
    json_object *o;
    int64_t x;
    int bad = 0;
    memset(c, 0, sizeof *c);
    if (!(o = parse_kind(&e, buf, len, NETMSG_KIND_CORR)))
        return -1;
    get_str(&e, o, "radar", c->radar, sizeof c->radar, 1, 1, &bad);
    get_str(&e, o, "solution", c->solution, sizeof c->solution, 1, 1, &bad);
    get_str(&e, o, "reference", c->reference, sizeof c->reference, 2, 1, &bad);
    get_str(&e, o, "source", c->source, sizeof c->source, 0, 0, &bad);
    get_int(&e, o, "status", INT_MIN, INT_MAX, &x, 1, &bad);
    c->status = (int)x;
    get_bool(&e, o, "converged", &c->converged, 1, &bad);
    x = 0;
    get_int(&e, o, "iterations", 0, INT_MAX, &x, 1, &bad);
    c->iterations = (int)x;
    get_int(&e, o, "n_radars", 0, INT_MAX, &x, 1, &bad);
    c->n_radars = (int)x;
    get_int(&e, o, "n_passes_total", 0, INT_MAX, &x, 1, &bad);
    c->n_passes_total = (int)x;
    get_int(&e, o, "n_clusters", 0, INT_MAX, &x, 1, &bad);
    c->n_clusters = (int)x;
    get_dbl(&e, o, "sigma0_sq", &c->sigma0_sq, 1, &bad);
    get_terms(&e, o, c, &bad);
    get_pass_ids(&e, o, c, &bad);
    json_object_put(o);
    if (bad) {
        netmsg_corr_free(c);
        return -1;
    }
    return 0;
}

void
netmsg_pass_free(netmsg_pass *p)
{
    free(p->obs);
    free(p->sigma);
    free(p->refr);
    free(p->refr_de);
    memset(p, 0, sizeof *p);
}

void
netmsg_corr_free(netmsg_corr *c)
{
    free(c->pass_ids);
    memset(c, 0, sizeof *c);
}
