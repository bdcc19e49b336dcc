/*
 * selfcal/fusion.h - fusion of the bias information of successive passes
 * of one radar (what the daemon runs after every pass:
 * summing the reduced informations is the joint multi-arc
 * solution with independent arcs, linearised at each pass's estimate).
 *
 * Signs (measured = true + bias; the correction a unit must
 * apply is -bias).  The unit adds its zero-value correction c to its raw
 * output:  output = raw + c,  raw = true + b_raw.  So the bias a pass sees
 * is
 *     b_seen = b_raw + c
 * and a correction c = -b_raw makes b_seen = 0.  The fusion estimates the
 * radar's raw bias b_raw, which corrections do not change: pass k with
 * its reduced information (Lambda_k, eta_k) linearised at b_lin_k (its
 * estimate of b_seen) and the correction c_k in force while it was
 * measured says
 *     Lambda_k (b_raw - (b_lin_k - c_k)) = eta_k,
 * and the fused estimate solves the sum of these (information form).  The
 * correction to write next is -b_raw_fused; the bias the next pass will
 * see is b_raw + c_new.
 *
 * Forgetting (slow drift): before a pass at time t is added, the fused
 * information is multiplied by exp(-(t - t_last) / tau) (tau = 0: none).
 * Consistency: the pass's own estimate of b_raw, u_k = b_lin_k +
 * Lambda_k^-1 eta_k - c_k, against the fused one: innovation nu = u_k -
 * b_fused, covariance S = Lambda_k^-1 + P_fused, chi2 = nu' S^-1 nu with
 * nb degrees of freedom; above the gate the pass is flagged and held, not
 * merged.  When confirm_n passes in a row are flagged and agree with each
 * other (their combination passes the same gate), the fused state
 * restarts from them (a step in the biases, e.g. after maintenance).
 *
 * The state is fixed-size and serialises to a short text exactly.
 */
#ifndef SELFCAL_FUSION_H
#define SELFCAL_FUSION_H

#include <stddef.h>

#include "selfcal/time.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

#define SC_FUSE_NB_MAX 4     /* R0, A0, E0, dT */

/* one pass's contribution */
typedef struct {
    sc_epoch t;                           /* pass time (e.g. mid-pass) */
    int nb;                               /* 3 (R0, A0, E0) or 4 (+ dT) */
    double lambda[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX]; /* reduced information
                                             (m, rad, s units; no priors) */
    double eta[SC_FUSE_NB_MAX];           /* reduced right side at b_lin */
    double b_lin[SC_FUSE_NB_MAX];         /* linearisation point: the
                                             pass's b_seen estimate */
    double correction[SC_FUSE_NB_MAX];    /* c in force during the pass */
} sc_fuse_pass;

typedef struct {
    /* configuration */
    int nb;                               /* 3 or 4 */
    double tau_s;                         /* forgetting time, 0 = none */
    double gate_chi2;                     /* flag above (default chi2(nb)
                                             99% point: 11.345 for 3) */
    int confirm_n;                        /* restart after this many
                                             agreeing flagged passes (2;
                                             0 = never) */
    /* state */
    int n_merged, n_flagged, n_restarts;
    int have_t;
    sc_epoch t_last;                      /* last merged pass */
    double info[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX]; /* fused information */
    double y[SC_FUSE_NB_MAX];             /* info * b_raw_fused */
    /* flagged passes held since the last merge, combined the same way */
    int n_pending;
    sc_epoch t_pending;
    double p_info[SC_FUSE_NB_MAX][SC_FUSE_NB_MAX];
    double p_y[SC_FUSE_NB_MAX];
} sc_fusion;

/* what sc_fuse_add did with a pass */
enum {
    SC_FUSE_FIRST = 0,     /* first pass: the fused state starts from it */
    SC_FUSE_MERGED = 1,    /* consistent: merged */
    SC_FUSE_FLAGGED = 2,   /* inconsistent: held, not merged */
    SC_FUSE_RESTARTED = 3  /* confirm_n agreeing flagged passes: restarted */
};

/*
 * sc_fuse_init - an empty fusion for nb biases.
 * Given: nb (1..4), tau_s (>= 0, s; 0 = no forgetting).
 * Returned: *f: gate at the chi2(nb) 99% point, confirm_n = 2.
 * Status: SC_OK, SC_EINVAL.
 */
int sc_fuse_init(sc_fusion *f, int nb, double tau_s);

/*
 * sc_fuse_check - the consistency test of a pass against the fused state
 * (forgetting applied up to the pass's time), without changing it.
 * Given: f, pass (pass->nb == f->nb).
 * Returned: *chi2 (nu' S^-1 nu; 0 when f is empty), u[nb] (the pass's own
 *   estimate of b_raw; may be NULL).
 * Status: SC_OK; SC_ESINGULAR (pass information not positive definite);
 *   SC_EINVAL (NULL, NaN, nb mismatch).
 */
int sc_fuse_check(const sc_fusion *f, const sc_fuse_pass *pass, double *chi2, double u[]);

/*
 * sc_fuse_add - add one pass.
 * Given: f, pass (times non-decreasing).
 * Returned: f updated; *outcome SC_FUSE_*; *chi2 of the check.
 * Status: SC_OK; errors as sc_fuse_check (f untouched).
 */
int sc_fuse_add(sc_fusion *f, const sc_fuse_pass *pass, int *outcome, double *chi2);

/*
 * sc_fuse_estimate - the fused raw bias and its covariance at time t
 * (forgetting up to t; t may be NULL: at the last merge).
 * Returned: b_raw[nb], cov[nb][SC_FUSE_NB_MAX] (may be NULL), and
 *   correction[nb] = -b_raw (may be NULL): what the unit should hold.
 * Status: SC_OK; SC_ENODATA (nothing merged); SC_ESINGULAR.
 */
int sc_fuse_estimate(const sc_fusion *f, const sc_epoch *t, double b_raw[],
                     double cov[][SC_FUSE_NB_MAX], double correction[]);

/*
 * sc_fuse_save - the state as text: "selfcal-fusion 1" then one
 * "key values..." line per member, every double in %.17g (exact on
 * reading back with strtod).
 * Given: f, buf of cap bytes.
 * Returned: buf, NUL-terminated.
 * Status: the length written (>= 0), SC_EFULL (cap too small; buf holds a
 *   truncated, terminated text), SC_EINVAL.
 */
int sc_fuse_save(const sc_fusion *f, char *buf, size_t cap);

/*
 * sc_fuse_load - read the text of sc_fuse_save.
 * Given: text (NUL-terminated).
 * Returned: *f, bit for bit the saved state.
 * Status: SC_OK; SC_EPARSE (unknown version, missing or malformed line,
 *   values out of range; *f untouched); SC_EINVAL (NULL).
 */
int sc_fuse_load(sc_fusion *f, const char *text);

SC_END_DECLS

#endif
