/*
 * selfcal/campaign.h - calibration campaigns: passes of one or more
 * satellites by one or more radars over days, linked through the dynamics
 * in clusters, with each radar's pointing model estimated.
 *
 * Why: one pass cannot separate the azimuth (and range) zero from the
 * orbit (their correlation with the state is 0.9995-1.0000), so fusing
 * independent passes only averages the single-pass sigma down.  Passes of
 * one satellite a revolution or two apart, fitted with one state, break
 * that degeneracy (the orbit must join them); at the precision this gives
 * (~1e-3 mrad) the radar's other systematic terms dominate and are
 * estimated with the zero values.
 *
 * The problem:
 *   passes    the caller's observations of one satellite (target id) by
 *             one radar, sorted; normal points (npoint.h) or samples, with
 *             optional per-point sigmas and per-point modelled refraction
 *   clusters  formed here: the passes of one target whose start lies
 *             within the link window of the cluster's first pass share one
 *             state (r, v) at the cluster's epoch (mid-time of its highest
 *             pass), in the instant inertial frame at that epoch; a
 *             cluster longer than drag_after_revs revolutions also
 *             estimates an empirical along-track acceleration (or the
 *             drag parameter B: cluster_extra)
 *   globals   per radar, the terms below (SC_CT_*), each estimated, held
 *             at its value, or held because the passes cannot determine
 *             it (the observability gate)
 * Observation model of radar q, pass of cluster k, a recorded tag t, with
 * A, E the measured (encoder) angles of that observation:
 *   R = (1 + RS) R_true(X_k, t - dT) + R0 + KR dR_refr
 *   A = A_true + IA + CA sec E + NPAE tan E + (TN sin A - TE cos A) tan E
 *       + ACEC cos A + ACES sin A
 *   E = E_true + IE + TN cos A + TE sin A + TF cos E + KR dE_refr
 * (measured = true + term; the forms of the preprocessing's step 4 made
 * linear: TN = tilt cos At, TE = tilt sin At; dR_refr, dE_refr the
 * refraction the preprocessing removed, so KR is the error of its scale;
 * dT the time-tag bias, recorded tag = true tag + dT).  R0 = A0 and IE =
 * E0 of the single-pass solve.
 * Refraction coupling (a pass with refr_de): the preprocessing removed the
 * bending B and delay D at the apparent elevation E - e0_prep, where the
 * pointing model says E - bE (bE = IE + TN cos A + TE sin A + TF cos E,
 * this point's elevation terms); to first order the points then hold
 *   E += -B'(E) (bE - e0_prep),   R += -D'(E) (bE - e0_prep)
 * which the model adds (and the elevation terms' partials carry).  Without
 * it a tilt shows up 1-2 % larger at 10 degrees (B' ~ -0.017 there), about
 * a sigma of TN, TE, IE and TF on a 3-day campaign.
 *
 * Solve: Gauss-Newton / Levenberg-Marquardt (lm.c, the one iteration of
 * the library) on all cluster states and the globals together, by block
 * elimination: every cluster's 6x6 (7x7) block is eliminated into the
 * small global system (at most SC_CAMP_NG_MAX), which is solved, then the
 * cluster steps by back substitution.  Every cluster is relinearised at
 * every iteration.  Memory: one caller buffer (sc_camp_work_size), no
 * heap; cost per iteration ~ one propagation with the STM per cluster and
 * one observation-model evaluation per point.
 *
 * Prefix sc_camp_ (SC_CT_ for the terms).
 */
#ifndef SELFCAL_CAMPAIGN_H
#define SELFCAL_CAMPAIGN_H

#include <stddef.h>
#include <stdint.h>

#include "selfcal/force.h"
#include "selfcal/obsmodel.h"
#include "selfcal/time.h"
#include "selfcal/api.h"

SC_BEGIN_DECLS

/* the global terms of one radar, in this order */
enum {
    SC_CT_R0 = 0,   /* range zero, m */
    SC_CT_IA,       /* azimuth zero (A0), rad */
    SC_CT_IE,       /* elevation zero (E0), rad */
    SC_CT_CA,       /* collimation (sec E in azimuth), rad */
    SC_CT_NPAE,     /* axis non-perpendicularity (tan E in azimuth), rad */
    SC_CT_TN,       /* azimuth-axis tilt toward north, rad */
    SC_CT_TE,       /* azimuth-axis tilt toward east, rad */
    SC_CT_TF,       /* flexure (cos E in elevation), rad */
    SC_CT_RS,       /* range scale, dimensionless (1e-6 = 1 ppm) */
    SC_CT_ACEC,     /* azimuth encoder eccentricity, cos A term, rad */
    SC_CT_ACES,     /* azimuth encoder eccentricity, sin A term, rad */
    SC_CT_KR,       /* refraction scale error, dimensionless */
    SC_CT_DT,       /* time-tag bias, s */
    SC_CT_N
};

#define SC_CAMP_MAX_RADARS 4
#define SC_CAMP_NG_MAX (SC_CT_N * SC_CAMP_MAX_RADARS)   /* 52 */
#define SC_CAMP_NX_MAX 7          /* r, v, and an along-track
                                     acceleration or B */

/* a long cluster's 7th parameter (sc_camp_config.cluster_extra) */
enum { SC_CAMP_EXTRA_ALONG = 0, SC_CAMP_EXTRA_DRAG = 1 };
/* how its partials are formed (sc_camp_config.extra_partials) */
enum { SC_CAMP_PARTIALS_STM = 0, SC_CAMP_PARTIALS_FD = 1 };

/* the default set of estimated terms: the nine of a radar's pointing
 * model and range calibration (ACEC, ACES, KR and dT are optional) */
#define SC_CT_BIT(t) (1u << (t))
#define SC_CT_DEFAULT_SET                                                        \
    (SC_CT_BIT(SC_CT_R0) | SC_CT_BIT(SC_CT_IA) | SC_CT_BIT(SC_CT_IE) |           \
     SC_CT_BIT(SC_CT_CA) | SC_CT_BIT(SC_CT_NPAE) | SC_CT_BIT(SC_CT_TN) |         \
     SC_CT_BIT(SC_CT_TE) | SC_CT_BIT(SC_CT_TF) | SC_CT_BIT(SC_CT_RS))
#define SC_CT_ZERO_SET                                                           \
    (SC_CT_BIT(SC_CT_R0) | SC_CT_BIT(SC_CT_IA) | SC_CT_BIT(SC_CT_IE))

typedef struct {
    const sc_station *st;
    unsigned estimate;            /* SC_CT_BIT set of terms wanted
                                     (default SC_CT_DEFAULT_SET) */
    int reference;                /* 1: every term held at value[] (a
                                     reference radar) */
    double value[SC_CT_N];        /* held value, or prior mean (default 0) */
    double prior_sigma[SC_CT_N];  /* > 0: a prior on an estimated term
                                     (default 0: none) */
    double consider_sigma[SC_CT_N]; /* the uncertainty of a term that is not
                                     estimated (not wanted, or held by the
                                     gate) for the consider covariance;
                                     a held term with a prior uses the prior
                                     (defaults: R0 50 m, IA and IE 10 mrad -
                                     zero values are what is calibrated;
                                     the other angle terms 0.1 mrad, RS
                                     10 ppm, KR 0.05, dT 0: the timing
                                     system's, give one to see its cost) */
    double sigma[3];              /* per-sample noise when a pass gives no
                                     per-point sigmas: m, rad, rad (default
                                     the seed's 5 m, 0.14 mrad, 0.14 mrad) */
} sc_camp_radar;

typedef struct {
    int target;                   /* satellite id (any int; passes with
                                     the same id are the same satellite) */
    int radar;                    /* index into the radars */
    const sc_obs *obs;            /* sorted by tag; caller-owned */
    int n;
    const double (*sigma)[3];     /* NULL, or per-point sigmas (m, rad,
                                     rad), e.g. normal points' */
    const double (*refr)[2];      /* NULL, or the refraction the
                                     preprocessing removed per point: range
                                     delay (m), elevation bending (rad); the
                                     partials of KR (zero without) */
    const double (*refr_de)[2];   /* NULL, or per point the derivatives of
                                     the refraction removed with respect to
                                     the apparent elevation: dD/dE (m/rad),
                                     dB/dE (rad/rad), with e0_prep: the
                                     coupling below */
    double e0_prep;               /* the elevation bias the preprocessing
                                     evaluated the refraction at (rad; in
                                     the frame of the globals: corrections
                                     in force taken off) */
} sc_camp_pass;

/* Earth orientation at an epoch: UT1-UTC (s), pole x, y (rad) */
typedef int (*sc_camp_eop_fn)(void *ctx, sc_epoch t, double *dut1_s, double *xp_rad,
                              double *yp_rad);

typedef struct {
    /* frames and dynamics of every cluster */
    const sc_leap_table *lt;      /* may be NULL (ERFA's own table) */
    sc_camp_eop_fn eop;           /* NULL: dut1 = xp = yp = 0 */
    void *eop_ctx;
    int frame_model;              /* sc_iframe_model (default ERFA) */
    const sc_force_model *force;  /* template copied per cluster, its frame
                                     set to the cluster's; NULL only with
                                     prop.method SC_PROP_TWO_BODY */
    sc_prop_config prop;          /* RKF78 with the STM (default) */
    sc_obs_config obs;            /* light time, tag reference */
    /* clusters */
    double link_window_revs;      /* passes of one target starting within
                                     this many revolutions of a cluster's
                                     first pass join it (default 2; 0 =
                                     every pass alone) */
    double drag_after_revs;       /* clusters longer than this many
                                     revolutions get a 7th parameter,
                                     cluster_extra (default 1; < 0 never) */
    int cluster_extra;            /* SC_CAMP_EXTRA_ALONG (default): a
                                     constant empirical along-track
                                     acceleration (m/s^2, along the inertial
                                     velocity), which absorbs what the
                                     model lacks along the track (drag
                                     model error, solar pressure);
                                     SC_CAMP_EXTRA_DRAG: the drag parameter
                                     B (m^2/kg; the template must have
                                     drag on) */
    double along_prior_m_s2;      /* prior sigma of the along-track
                                     acceleration (default 1e-6; 0 none) */
    int extra_partials;           /* the along-track acceleration's partials:
                                     SC_CAMP_PARTIALS_STM (default) from the
                                     STM, dx/dp = Phi(t) int Phi^-1 [0; u]
                                     (Simpson on the trajectory's nodes);
                                     SC_CAMP_PARTIALS_FD a second
                                     propagation, forward difference (B:
                                     always the latter) */
    int gate;                     /* 1: the link consistency gate (default) */
    double gate_alpha;            /* its false-split probability (default
                                     1e-3) */
    int max_gate_rounds;          /* at most this many split-and-resolve
                                     rounds (default 4) */
    /* observability gate */
    double obs_max_sigma_ratio;   /* a term whose formal sigma exceeds this
                                     fraction of its consider sigma is not
                                     determined by the passes and is held
                                     (default 0.5) */
    double obs_max_vif;           /* ... or whose variance inflation against
                                     the other terms exceeds this (default
                                     1e6) */
    /* iteration and editing (as sc_ma_problem) */
    int max_iter;                 /* default 40 */
    double conv_tol;              /* default 1e-3 sigma (as sc_estimate:
                                     convergence is quadratic, what is left
                                     after that step is ~1e-6 sigma) */
    double edit_k;                /* default 5, 0 = off */
    double rcond_min;             /* default 1e-12 */
    int min_obs;                  /* per pass (default 10) */
    double min_arc_s;             /* per pass (default 60 s) */
    double drag_db_rel;           /* default 1e-3 */
    double drag_prior_rel;        /* a cluster's B has the prior B0 +-
                                     drag_prior_rel B0, B0 the template's
                                     (default 1: 100 %; 0 = none).  Over one
                                     or two revolutions B is weakly
                                     determined (a 1000-km orbit feels
                                     almost no drag); the prior keeps it
                                     physical and the iteration from
                                     wandering along its valley */
} sc_camp_config;

/* why a term ended as it did (sc_camp_term.status) */
enum {
    SC_CAMP_ESTIMATED = 0,
    SC_CAMP_NOT_WANTED = 1,       /* not in the radar's estimate set: held
                                     at value[], in the consider covariance */
    SC_CAMP_HELD_SIGMA = 2,       /* held by the gate: sigma above
                                     obs_max_sigma_ratio x consider sigma */
    SC_CAMP_HELD_VIF = 3,         /* held by the gate: variance inflation
                                     above obs_max_vif (degenerate with the
                                     other terms in this geometry) */
    SC_CAMP_HELD_NOINFO = 4,      /* held: no information at all (e.g. KR
                                     without refraction values, dT without
                                     a reference) */
    SC_CAMP_REFERENCE = 5         /* reference radar: held */
};

typedef struct {
    double value;                 /* estimate, or the held value */
    double sigma;                 /* formal (0 when held) */
    double sigma_consider;        /* formal + the held terms' uncertainty */
    double sigma_alone;           /* what the passes would give for it with
                                     every other global known (its
                                     information after the orbits only) */
    double vif;                   /* variance inflation against the other
                                     estimated globals ((sigma/sigma_alone)^2
                                     of the eliminated system) */
    double gate_sigma;            /* the sigma the gate judged (held terms:
                                     the one that made it fail) */
    int status;                   /* SC_CAMP_* */
    int index;                    /* position in the estimated vector, -1 */
    double shift_per_consider[SC_CT_N]; /* for a held term: the change of each
                                     term of its radar per consider sigma of
                                     it (what leaving it out can cost) */
} sc_camp_term;

/* a link decision */
enum {
    SC_CAMP_LINK_SINGLE = 0,      /* one pass: nothing to link */
    SC_CAMP_LINK_KEPT = 1,        /* passed the gate */
    SC_CAMP_LINK_UNTESTED = 2     /* gate off, or the round limit reached
                                     before it was tested */
};

typedef struct {
    int target;
    int first, n_pass;            /* passes order[first .. first+n_pass-1] */
    int ref_pass;                 /* the pass of its epoch (its highest) */
    sc_epoch t0;                  /* epoch of the state: mid-time of
                                     ref_pass */
    double span_s;                /* first tag to last tag */
    double revs;                  /* span in revolutions */
    int nx;                       /* 6, or 7 with the 7th parameter */
    int extra;                    /* what x[6] is when nx = 7:
                                     SC_CAMP_EXTRA_ALONG or _DRAG */
    double x[SC_CAMP_NX_MAX];     /* state at t0, instant inertial frame;
                                     [6] the along-track acceleration
                                     (m/s^2) or B (m^2/kg) when nx = 7 */
    double x_gcrs[6], x_itrs[6];  /* the same in GCRS and ITRS (m, m/s) */
    double sigma[SC_CAMP_NX_MAX]; /* formal, instant inertial frame */
    double cov[SC_CAMP_NX_MAX][SC_CAMP_NX_MAX];
    int link;                     /* SC_CAMP_LINK_* */
    double link_chi2;             /* gate statistic: (chi2 linked - sum of
                                     the passes alone) / variance factor */
    double link_limit;            /* its critical value */
    int link_dof;
    int from_split;               /* 1: made by splitting a cluster that
                                     failed the gate (its statistic and
                                     limit in split_chi2, split_limit) */
    double split_chi2, split_limit;
} sc_camp_cluster;

typedef struct {
    int cluster;                  /* its cluster */
    int n_used[3], n_edited[3];
    double rms[3];                /* residual rms (m, rad, rad) */
    double mean[3];               /* residual mean */
    double chi2;                  /* weighted, used points */
    double chi2_alone;            /* its own fit (orbit free, globals held):
                                     for the gate; 0 when not computed */
    double max_el_rad;
} sc_camp_pass_stat;

typedef struct {
    int n_radars, n_passes, n_clusters;
    sc_camp_term term[SC_CAMP_MAX_RADARS][SC_CT_N];
    int ng;                       /* estimated globals */
    int g_radar[SC_CAMP_NG_MAX], g_term[SC_CAMP_NG_MAX]; /* what each is */
    double cov[SC_CAMP_NG_MAX][SC_CAMP_NG_MAX];   /* formal */
    double cov_consider[SC_CAMP_NG_MAX][SC_CAMP_NG_MAX];
    double corr[SC_CAMP_NG_MAX][SC_CAMP_NG_MAX];  /* of the formal one */
    sc_camp_cluster *cluster;     /* [n_clusters], in the workspace */
    sc_camp_pass_stat *pass;      /* [n_passes], in the caller's order */
    int *order;                   /* [n_passes]: pass indices by cluster */
    int n_links_tested, n_links_split, gate_rounds;
    int n_held;                   /* terms held by the observability gate */
    double chi2, sigma0_sq;
    long n_rows;
    int iterations, converged;
    double rcond_global, rcond_cluster_min;
    const char *why;              /* static reason for a failure, or "" */
} sc_camp_result;

/*
 * Incremental updates (sc_camp_update).  A rolling campaign gains one pass
 * at a time and most of its clusters do not change.  A cache in caller
 * memory keeps, per cluster, its linearisation at the solution it was last
 * evaluated at: the normal blocks over its state and every global term,
 * the right-hand sides, chi-square, editing counts and pass statistics,
 * and the state and globals they were formed at.  The next update finds
 * each cluster whose passes are unchanged (same digest of every
 * observation, sigma, refraction value, radar and station) and uses its
 * blocks as the quadratic model of its cost about that point: exact for
 * the terms that enter linearly, second order in the state step
 * otherwise (a cluster whose state has moved more than relin_pos_m from
 * its point is marked stale and relinearised at the following update).
 * Only new or changed clusters are propagated; a new cluster whose epoch
 * pass, or a pass of one, was in a cached cluster starts from that
 * cluster's state (propagated to its epoch) instead of a single-pass
 * solve.  Anything but the passes that changes the model (force model,
 * Earth orientation, configuration) needs sc_camp_cache_clear; the
 * configuration's scalars and the radars' sigmas and stations are checked
 * here and clear it themselves.
 */
#define SC_CAMP_LIN_MAX_PASS 8    /* clusters with more passes are not kept */
#define SC_CAMP_CACHE_PASSES 256  /* passes whose period is kept */

typedef struct {
    uint64_t key;                 /* digest of its passes; 0: a free entry */
    uint64_t ref_key;             /* digest of its epoch pass */
    uint64_t pass_key[SC_CAMP_LIN_MAX_PASS];
    int n_pass, nx, stale;
    long used;                    /* the update that last used it */
    double x[SC_CAMP_NX_MAX];     /* the point: state at its epoch ... */
    double g[SC_CAMP_NG_MAX];     /* ... and every global */
    double nxx[SC_CAMP_NX_MAX][SC_CAMP_NX_MAX], bx[SC_CAMP_NX_MAX];
    double nxg[SC_CAMP_NX_MAX][SC_CAMP_NG_MAX];
    double ngg[SC_CAMP_NG_MAX][SC_CAMP_NG_MAX], bg[SC_CAMP_NG_MAX];
    double chi2, edit_cost;
    double nsum2[SC_CAMP_MAX_RADARS][3], nmax[SC_CAMP_MAX_RADARS][3];
    int nused[SC_CAMP_MAX_RADARS][3], nedit[SC_CAMP_MAX_RADARS][3];
    sc_camp_pass_stat pass[SC_CAMP_LIN_MAX_PASS];
    int link, link_dof;
    double link_chi2, link_limit;
} sc_camp_lin;

typedef struct {
    sc_camp_lin *lin;             /* [cap], caller memory */
    int cap;
    double relin_pos_m;           /* default 10 m (sc_camp_cache_init) */
    /* kept between updates */
    uint64_t config_key;
    long seq;                     /* updates made */
    int have_solution;
    double g[SC_CAMP_NG_MAX];     /* the last solution's globals */
    int n_pk;                     /* passes' periods from their own orbits */
    uint64_t pk[SC_CAMP_CACHE_PASSES];
    double pk_period_s[SC_CAMP_CACHE_PASSES];
    /* the last update */
    int n_reused;                 /* clusters taken from the cache */
    int n_warm;                   /* new clusters started from a cached state */
    int n_cold;                   /* new clusters started from a pass alone */
    int n_stale;                  /* kept clusters that moved: relinearised next */
    int n_not_kept;               /* clusters not stored (cache full, too many
                                     passes, split by the link gate) */
} sc_camp_cache;

/*
 * sc_camp_defaults / sc_camp_radar_defaults - the defaults written in the
 * structures' comments (a radar: station st, the default set, no priors).
 */
void sc_camp_defaults(sc_camp_config *c);
void sc_camp_radar_defaults(sc_camp_radar *r, const sc_station *st);

/*
 * sc_camp_work_size - bytes of workspace sc_camp_solve needs.
 * Given: c, passes[n_pass], n_radar.
 * Returned: the size, 0 for bad arguments (NULL, counts < 1, n_radar above
 *   SC_CAMP_MAX_RADARS, a pass with n < 1).
 * Notes: per pass its bookkeeping; per possible cluster (at most n_pass)
 *   its frame, force model and blocks (~20 kB); the trajectory buffer for
 *   the longest cluster the link window allows.  A 7-day campaign of 80
 *   passes: ~2 MB.
 */
size_t sc_camp_work_size(const sc_camp_config *c, const sc_camp_pass *passes, int n_pass,
                         int n_radar);

/*
 * sc_camp_solve - the campaign solve.
 * Given: c; radars[n_radar]; passes[n_pass] (each radar index valid, each
 *   pass sorted, finite, at least min_obs usable points over min_arc_s);
 *   buf[size] (size >= sc_camp_work_size; any alignment; the result's
 *   arrays point into it, so it must outlive the result).
 * Returned: *res.
 * Status: SC_OK; SC_ENOCONV (not converged: res holds the last iterate);
 *   SC_ESINGULAR (a cluster block or the global system singular after the
 *   gate); SC_ENODATA (a pass too short, no initial orbit for a cluster);
 *   SC_EFULL (buffer too small, a cluster's trajectory beyond it);
 *   SC_EINVAL (NULL, NaN, bad indices, sigmas not > 0, dT wanted without a
 *   reference radar).  res->why
 *   says which.
 * Notes:
 *  1 Clusters: passes grouped by target, in time order; a pass joins the
 *    current cluster when it starts within link_window_revs revolutions
 *    (the period from the initial orbit of the cluster's first pass) of
 *    the cluster's first tag.  Each cluster's epoch is the mid-time of its
 *    highest pass (ref_pass); its frame spans the cluster; its force
 *    model is the template initialised over that span.
 *  2 Start: each cluster's state from its highest pass alone (initial
 *    orbit, then the single-pass fit with R0, A0, E0 of its radar free;
 *    when that is singular - a low pass - the orbit alone with the globals
 *    held), the globals at value[].
 *  3 Observability gate, at the start and again at the solution (re-solved
 *    when a verdict changed): from the eliminated global system S (all
 *    SC_CT_N terms of every radar, orbits eliminated), a wanted term whose
 *    sigma in S restricted to the wanted-and-not-held terms exceeds
 *    obs_max_sigma_ratio times its consider sigma, or whose variance
 *    inflation exceeds obs_max_vif, or which has no information, is held
 *    at value[] - the worst first, one at a time, until every estimated
 *    term passes.  Held and not-wanted terms with a consider sigma enter
 *    cov_consider = P + K C K', K = -S_ee^-1 S_ec, C = diag(consider^2).
 *  4 Link gate, after a converged solve: for each cluster of several
 *    passes, chi2 of the cluster with the globals at the solution against
 *    the sum of its passes fitted alone (each its own orbit, globals held);
 *    the difference over the variance factor is chi-square with
 *    6 (n_pass - 1) - (nx - 6) degrees of freedom under a valid link; above
 *    its 1 - gate_alpha point (Wilson-Hilferty) the cluster is split at its
 *    widest gap and the campaign re-solved (at most max_gate_rounds).
 *  5 A campaign of one pass with the zero set is the single-pass solve
 *    (sc_estimate); one cluster of two passes is sc_ma_solve's linked arc;
 *    link_window_revs 0 with the zero set is the fusion of the passes'
 *    reduced bias information at the solution (tests/test_campaign.c).
 */
int sc_camp_solve(const sc_camp_config *c, const sc_camp_radar *radars, int n_radar,
                  const sc_camp_pass *passes, int n_pass, void *buf, size_t size,
                  sc_camp_result *res);

/*
 * sc_camp_cache_init - an empty cache over lin[cap] (cap >= 1; a 3-day
 *   campaign has ~25 clusters, a week ~60).  sc_camp_cache_clear - forget
 *   every linearisation (after a change of the force model, Earth
 *   orientation or anything else outside the passes).
 */
void sc_camp_cache_init(sc_camp_cache *cc, sc_camp_lin *lin, int cap);
void sc_camp_cache_clear(sc_camp_cache *cc);

/*
 * sc_camp_update - sc_camp_solve with a cache (above): the same problem,
 *   arguments and status; cache NULL is sc_camp_solve.  Returned also: the
 *   cache, holding every cluster of this solution (the n_* counts say what
 *   this update reused).  The result differs from a solve without the
 *   cache by the second-order change of the kept clusters' models over
 *   their step since their point (tests/test_campaign.c: below 1e-3
 *   sigma).  Clusters the link gate splits are re-solved at every update.
 */
int sc_camp_update(const sc_camp_config *c, const sc_camp_radar *radars, int n_radar,
                   const sc_camp_pass *passes, int n_pass, void *buf, size_t size,
                   sc_camp_cache *cache, sc_camp_result *res);

/* sc_camp_term_name - "R0", "IA", ... "DT" (static); "" out of range */
const char *sc_camp_term_name(int term);

/* sc_camp_term_unit_scale - factor to the reporting unit of a term and
 * that unit: m, mrad, ppm or ms (static) */
double sc_camp_term_unit_scale(int term, const char **unit);

/* sc_camp_status_text - a sentence for a term's SC_CAMP_* status */
const char *sc_camp_status_text(int status);

/*
 * sc_camp_partials - the global partials of one observation (for tools
 * and tests): d(R, A, E)/d(term) at the measured angles az, el, the model
 * range r_true, the rates (for dT) and the refraction values (may be NULL).
 * Returned: d[3][SC_CT_N].
 */
void sc_camp_partials(double az_rad, double el_rad, double r_true_m, const double rate[3],
                      const double refr[2], double d[3][SC_CT_N]);

SC_END_DECLS

#endif
