/*
 * test_obsmodel.c - the two-way radar observation model (lib/obsmodel.c).
 *
 * Independent answers:
 *  - a target in uniform straight motion seen from a static station: the
 *    light-time equation is a quadratic with a closed-form root;
 *  - a real (rotating) station and a two-body LEO: the light-time range
 *    minus the instantaneous range, to first order -tau u.(V_sat - V_sta),
 *    and the first-order line of sight X(t_r) - V tau - S(t_r);
 *  - partials against central finite differences of sc_obs_predict on
 *    re-propagated trajectories, rates against finite differences in time;
 *  - the same physical event tagged at reception, transmission and bounce.
 * Trajectories: the test's own zero-force callback (RKF78 is then exact:
 * every stage of a Runge-Kutta method reproduces a linear motion), or the
 * library's analytic two-body propagator (exact to 1e-15 relative).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "selfcal/selfcal.h"

#define NODES 256

static sc_traj_node g_nodes[NODES], g_nodes2[NODES];

/* ---- helpers ------------------------------------------------------------ */

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double
norm3(const double a[3])
{
    return sqrt(dot3(a, a));
}

static int
zero_accel(void *ctx, double t_s, const double r[3], const double v[3], double a[3],
           double dadr[3][3], double dadv[3][3])
{
    (void)ctx;
    (void)t_s;
    (void)r;
    (void)v;
    (void)dadr;
    (void)dadv;
    a[0] = a[1] = a[2] = 0.0;
    return SC_OK;
}

static sc_epoch
epoch0(void)
{
    sc_epoch t0;
    assert_int_equal(sc_time_from_iso(NULL, "2026-03-01T04:00:00Z", &t0), SC_OK);
    return t0;
}

/* az, el of an inertial vector seen from st at t (frames module) */
static void
angles_of(const sc_iframe *fr, const sc_station *st, double t, const double los_i[3],
          double *az, double *el)
{
    double m[3][3], e[3], n[3], r;
    int i;
    assert_int_equal(sc_iframe_to_itrs(fr, t, m, NULL), SC_OK);
    for (i = 0; i < 3; i++)
        e[i] = dot3(m[i], los_i);
    for (i = 0; i < 3; i++)
        n[i] = st->r_lp[0][i] * e[0] + st->r_lp[1][i] * e[1] + st->r_lp[2][i] * e[2];
    assert_int_equal(sc_nue_to_rae(n, &r, az, el), SC_OK);
}

/* ---- 1. closed form: uniform motion, static station --------------------- */

/*
 * A station at the north pole of a frame that turns about the z axis (the
 * seed's rotation model, no polar motion) stays at one inertial point (to
 * 6.4e-5 m: 1e-11 rad off the pole, which sc_station_init refuses), so
 * for a target X(t) = X0 + V t the light time solves
 *   c tau = |D - V tau| (reception, D = X(t_r) - S)
 *   c tau = |D + V tau| (transmission, D = X(t_t) - S)
 * exactly: (c^2 - V^2) tau^2 +- 2 (D.V) tau - |D|^2 = 0, whose positive
 * root is |D|^2 / (+-(D.V) + sqrt((D.V)^2 + (c^2 - V^2)|D|^2)) (written
 * without cancellation).  Up and down legs are equal: R = c tau.
 */
static double
tau_closed(const double d[3], const double v[3], double sgn)
{
    double c = SC_C_M_S, dv = dot3(d, v), dd = dot3(d, d), vv = dot3(v, v);
    return dd / (sgn * dv + sqrt(dv * dv + (c * c - vv) * dd));
}

static void
test_closed_form_uniform_motion(void **state)
{
    sc_station st;
    sc_iframe fr;
    sc_prop_config pc;
    sc_traj tr;
    sc_obs_config oc;
    double s[3], vs[3], x0[6], tags[3] = {0.05, 0.3, 0.7}, wr = 0, wt = 0, wa = 0;
    int i, k, ref;
    (void)state;

    /* 1e-11 rad from the pole: sc_station_init refuses the pole itself
     * (|cos(lat)| < SC_POLE_COS_MIN, the azimuth origin undefined) */
    assert_int_equal(sc_station_init(&st, 0.5 * SC_PI - 1e-11, 0.0, 0.0, 0.0, 0.0), SC_OK);
    assert_int_equal(sc_iframe_init(&fr, NULL, epoch0(), 0.0, 0.0, 0.0,
                                    SC_IFRAME_SEED_ROTATION, -10.0, 10.0), SC_OK);
    assert_int_equal(sc_iframe_station(&fr, &st, 0.7, s, vs), SC_OK);
    /* the premise: the station does not move (1e-11 rad leaves it 6.4e-5 m
     * off the axis: 4.7e-9 m/s, 3e-11 m over a light time, 2e-8 m over the
     * 4 s of the test: far below the 1e-6 m and 1e-12 rad checked) */
    assert_true(norm3(vs) < 1e-8);
    /* 1000 to 1500 km away, 7.9 km/s with a large radial component */
    x0[0] = 800e3; x0[1] = -300e3; x0[2] = s[2] + 900e3;
    x0[3] = 7000.0; x0[4] = 2500.0; x0[5] = -2700.0;
    sc_prop_defaults(&pc);
    assert_int_equal(sc_traj_init(&tr, g_nodes, NODES), SC_OK);
    assert_int_equal(sc_propagate(&pc, zero_accel, NULL, x0, 0.0, -2.0, 2.0, &tr), SC_OK);

    for (ref = 0; ref < 3; ref++) {
        sc_obs_defaults(&oc);
        oc.tag_ref = (sc_timetag_ref)ref;
        for (k = 0; k < 3; k++) {
            double t = tags[k], d[3], xb[3], tau, tb, az, el, los[3];
            sc_obs_pred p;
            assert_int_equal(sc_obs_predict(&oc, &st, &fr, &tr, t, 0, &p), SC_OK);
            for (i = 0; i < 3; i++)
                d[i] = x0[i] + x0[3 + i] * t - s[i];
            if (ref == SC_TAG_RECEIVE)
                tau = tau_closed(d, x0 + 3, 1.0);
            else if (ref == SC_TAG_TRANSMIT)
                tau = tau_closed(d, x0 + 3, -1.0);
            else
                tau = norm3(d) / SC_C_M_S;
            tb = ref == SC_TAG_RECEIVE ? t - tau : ref == SC_TAG_TRANSMIT ? t + tau : t;
            for (i = 0; i < 3; i++) {
                xb[i] = x0[i] + x0[3 + i] * tb;
                los[i] = xb[i] - s[i];
            }
            angles_of(&fr, &st, tb + tau, los, &az, &el);
            /*
             * Range to 1 um: the iteration stops at |dtau| < 1e-12 s and
             * contracts by |V|/c = 2.6e-5, leaving 3e-17 s (1e-8 m); the
             * double's rounding of 1e6 m is 1e-10 m.  Times to 1e-15 s:
             * tags below 1 s carry 1.1e-16 s of rounding.  Angles: the
             * same line of sight through the same rotation, 1e-14 rad of
             * rounding; 1e-12 allowed.
             */
            wr = fmax(wr, fabs(p.range_m - SC_C_M_S * tau));
            wt = fmax(wt, fmax(fabs(p.t_bounce_s - tb), fabs(p.t_transmit_s - (tb - tau))));
            wa = fmax(wa, fmax(fabs(sc_wrap_pi(p.az_rad - az)), fabs(p.el_rad - el)));
            TU_CLOSE(p.range_m, SC_C_M_S * tau, 1e-6);
            TU_CLOSE(p.t_bounce_s, tb, 1e-15);
            TU_CLOSE(p.t_receive_s, tb + tau, 1e-15);
            TU_CLOSE(p.t_transmit_s, tb - tau, 1e-15);
            TU_CLOSE(sc_wrap_pi(p.az_rad - az), 0.0, 1e-12);
            TU_CLOSE(p.el_rad, el, 1e-12);
            assert_true(p.iterations >= 2 && p.iterations <= 8);
        }
    }
    printf("  closed form: max |dR| %.2e m, |dt| %.2e s, |dangle| %.2e rad\n", wr, wt, wa);
}

/* ---- a real station and a LEO in two-body motion ------------------------ */

typedef struct {
    sc_station st;
    sc_iframe fr;
    sc_prop_config pc;
    sc_traj tr;
    double x0[6];
} leo_case;

/* a satellite at 1000 km altitude seen at az 30, el 35 deg at T0, moving
 * at the circular speed, 80 % of it away from the station */
static void
leo_state(const leo_case *c, double x0[6])
{
    double s[3], vs[3], u_n[3], u[3], r_sat = SC_WGS84_A_M + 1000e3, su, rho, rh[3];
    double up[3], side[3], vc = sqrt(SC_WGS84_GM_M3_S2 / r_sat), a;
    int i;
    assert_int_equal(sc_iframe_station(&c->fr, &c->st, 0.0, s, vs), SC_OK);
    sc_rae_to_nue(1.0, 30.0 * SC_DEG_RAD, 35.0 * SC_DEG_RAD, u_n);
    for (i = 0; i < 3; i++)  /* M(0) = I: station frame -> inertial by R_lp */
        u[i] = c->st.r_lp[i][0] * u_n[0] + c->st.r_lp[i][1] * u_n[1] + c->st.r_lp[i][2] * u_n[2];
    su = dot3(s, u);
    rho = -su + sqrt(su * su - dot3(s, s) + r_sat * r_sat);
    for (i = 0; i < 3; i++)
        x0[i] = s[i] + rho * u[i];
    for (i = 0; i < 3; i++)
        rh[i] = x0[i] / r_sat;
    a = dot3(u, rh);
    for (i = 0; i < 3; i++)
        up[i] = u[i] - a * rh[i];          /* LOS across the local vertical */
    a = norm3(up);
    for (i = 0; i < 3; i++)
        up[i] /= a;
    side[0] = rh[1] * up[2] - rh[2] * up[1];
    side[1] = rh[2] * up[0] - rh[0] * up[2];
    side[2] = rh[0] * up[1] - rh[1] * up[0];
    for (i = 0; i < 3; i++)
        x0[3 + i] = vc * (0.8 * up[i] + 0.6 * side[i]);
}

static void
leo_setup(leo_case *c, int with_stm)
{
    assert_int_equal(sc_station_init(&c->st, 40.0 * SC_DEG_RAD, 116.0 * SC_DEG_RAD, 50.0,
                                     0.0, 0.0), SC_OK);
    assert_true(sc_iframe_init(&c->fr, NULL, epoch0(), 0.0, 0.0, 0.0, SC_IFRAME_ERFA,
                               -1000.0, 1000.0) >= 0);
    leo_state(c, c->x0);
    sc_prop_defaults(&c->pc);
    c->pc.method = SC_PROP_TWO_BODY;
    c->pc.with_stm = with_stm;
    assert_int_equal(sc_traj_init(&c->tr, g_nodes, NODES), SC_OK);
    assert_int_equal(sc_propagate(&c->pc, NULL, NULL, c->x0, 0.0, -200.0, 200.0, &c->tr), SC_OK);
}

static void
test_rotating_station_first_order(void **state)
{
    static leo_case c;
    sc_obs_config oc;
    double tags[4] = {-60.0, 0.0, 45.0, 120.0};
    int i, k;
    (void)state;
    leo_setup(&c, 0);
    sc_obs_defaults(&oc);
    for (k = 0; k < 4; k++) {
        double t = tags[k], x[6], s[3], vs[3], d[3], u[3], vrel[3], rho, tau, dr1, sag;
        double los[3], az, el;
        sc_obs_pred p;
        assert_int_equal(sc_traj_eval(&c.tr, t, x, NULL), SC_OK);
        assert_int_equal(sc_iframe_station(&c.fr, &c.st, t, s, vs), SC_OK);
        for (i = 0; i < 3; i++) {
            d[i] = x[i] - s[i];
            vrel[i] = x[3 + i] - vs[i];
        }
        rho = norm3(d);
        tau = rho / SC_C_M_S;
        for (i = 0; i < 3; i++)
            u[i] = d[i] / rho;
        /* R - rho = -tau u.(V_sat - V_sta) + O(v^2 tau^2 / rho, rho (v/c)^2) */
        dr1 = -tau * dot3(u, vrel);
        sag = tau * dot3(u, vs);              /* the station's share */
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, t, 0, &p), SC_OK);
        printf("  t %6.1f s: rho %.3f km, R - rho %.6f m, first order %.6f m "
               "(station motion %.4f m), diff %.2e m\n", t, rho / 1e3, p.range_m - rho,
               dr1, sag, p.range_m - rho - dr1);
        /*
         * Second-order terms: |V_perp|^2 tau^2 / (2 rho) <= 6e-4 m at
         * 2000 km, rho (u.V / c)^2 <= 8e-4 m, a tau^2 / 2 = 2e-4 m: 3e-3 m
         * covers them (2e-4 of the tens of metres asserted).  The station's
         * share is asserted to be far above that, so the test sees it.
         */
        assert_true(fabs(dr1) > 5.0);
        assert_true(fabs(sag) > 0.05);
        TU_CLOSE(p.range_m - rho, dr1, 3e-3);
        /*
         * Angles: the line of sight X(t_b) - S(t_r) = d - V_sat tau to first
         * order; the second order (V tau (u.V)/c + a tau^2/2 over rho)
         * is below 1e-9 rad; the effect itself is 25 m / rho ~ 1e-5 rad.
         */
        for (i = 0; i < 3; i++)
            los[i] = d[i] - x[3 + i] * tau;
        angles_of(&c.fr, &c.st, t, los, &az, &el);
        TU_CLOSE(sc_wrap_pi(p.az_rad - az) * cos(el), 0.0, 2e-9);
        TU_CLOSE(p.el_rad - el, 0.0, 2e-9);
    }
}

/* ---- 3. partials and rates against finite differences ------------------- */

static void
predict_x0(leo_case *c, const sc_obs_config *oc, const double x0[6], double t, double h[3])
{
    sc_traj tr;
    sc_obs_pred p;
    assert_int_equal(sc_traj_init(&tr, g_nodes2, NODES), SC_OK);
    assert_int_equal(sc_propagate(&c->pc, NULL, NULL, x0, 0.0, -200.0, 200.0, &tr), SC_OK);
    assert_int_equal(sc_obs_predict(oc, &c->st, &c->fr, &tr, t, 0, &p), SC_OK);
    h[0] = p.range_m;
    h[1] = p.az_rad;
    h[2] = p.el_rad;
}

/* largest |fd - analytic| over a row part, relative to that part's norm */
static double
partials_error(leo_case *c, const sc_obs_config *oc, double t)
{
    sc_obs_pred p;
    double fd[3][6], worst = 0.0;
    int i, j;
    assert_int_equal(sc_obs_predict(oc, &c->st, &c->fr, &c->tr, t, SC_OBS_WANT_PARTIALS, &p),
                     SC_OK);
    for (j = 0; j < 6; j++) {
        /* 10 m and 1 cm/s: truncation (h^2 |h'''| / 6 with |R'''| ~ t^3 /
         * rho^2) below 1e-10 relative; the two-body solution's own noise
         * (1e-15 of 7e6 m) over 2 cm/s against a partial of 10 s: 4e-8 */
        double x[6], hp[3], hm[3], step = j < 3 ? 10.0 : 1e-2;
        memcpy(x, c->x0, sizeof x);
        x[j] += step;
        predict_x0(c, oc, x, t, hp);
        x[j] -= 2.0 * step;
        predict_x0(c, oc, x, t, hm);
        for (i = 0; i < 3; i++)
            fd[i][j] = (i == 1 ? sc_wrap_pi(hp[i] - hm[i]) : hp[i] - hm[i]) / (2.0 * step);
    }
    for (i = 0; i < 3; i++) {
        int part;
        for (part = 0; part < 2; part++) {
            double nrm = 0.0, err = 0.0;
            for (j = 3 * part; j < 3 * part + 3; j++) {
                nrm += p.dh_dx0[i][j] * p.dh_dx0[i][j];
                if (fabs(fd[i][j] - p.dh_dx0[i][j]) > err)
                    err = fabs(fd[i][j] - p.dh_dx0[i][j]);
            }
            err /= sqrt(nrm);
            worst = err > worst ? err : worst;
        }
    }
    return worst;
}

static void
test_partials_fd(void **state)
{
    static leo_case c;
    sc_obs_config oc;
    double tags[3] = {-150.0, 10.0, 170.0}, e;
    int k;
    (void)state;
    leo_setup(&c, 1);
    sc_obs_defaults(&oc);
    for (k = 0; k < 3; k++) {
        oc.light_time = 0;
        e = partials_error(&c, &oc, tags[k]);
        printf("  t %6.1f s: partials vs FD, no light time: %.2e, ", tags[k], e);
        /* exact partials for the instantaneous model: FD noise only */
        assert_true(e < 1e-7);
        oc.light_time = 1;
        oc.tag_ref = SC_TAG_RECEIVE;
        e = partials_error(&c, &oc, tags[k]);
        printf("light time: %.2e (of the row norm), ", e);
        /* tag at reception: the exact partials, light-time terms included
         * (obsmodel.c receive_partials): FD noise only, as above */
        assert_true(e < 1e-7);
        oc.tag_ref = SC_TAG_TRANSMIT;
        e = partials_error(&c, &oc, tags[k]);
        printf("transmit tag %.2e\n", e);
        /*
         * Tags at transmission and bounce keep the dropped light-time
         * partials (obsmodel.h): holding the instants fixed misses
         * dt_b/dX = -u/c, which changes the range row by a relative
         * (u.V_sat - u.V_sta)/c <= (7.6 + 0.4) km/s / c = 2.7e-5 and adds
         * V_sat (u.dX)/c to the line of sight (|V_sat|/c = 2.5e-5 of the
         * angle rows' norm).  5e-5 allows a factor below 2 for the mixing
         * of the columns through Phi over 170 s; and the error must be
         * there (> 1e-6), or this branch would not be the dropped form.
         */
        assert_true(e < 5e-5 && e > 1e-6);
        oc.tag_ref = SC_TAG_RECEIVE;
    }
}

static void
test_rates_fd(void **state)
{
    static leo_case c;
    sc_obs_config oc;
    double tags[3] = {-150.0, 10.0, 170.0}, h = 1e-3, wr = 0, wa = 0;
    int k, ref, lt, i;
    (void)state;
    leo_setup(&c, 0);
    for (lt = 0; lt < 2; lt++)
        for (ref = 0; ref < 3; ref++)
            for (k = 0; k < 3; k++) {
                sc_obs_pred p, pp, pm;
                double fd[3];
                sc_obs_defaults(&oc);
                oc.light_time = lt;
                oc.tag_ref = (sc_timetag_ref)ref;
                assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, tags[k],
                                                SC_OBS_WANT_RATES, &p), SC_OK);
                assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, tags[k] + h, 0, &pp),
                                 SC_OK);
                assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, tags[k] - h, 0, &pm),
                                 SC_OK);
                fd[0] = (pp.range_m - pm.range_m) / (2 * h);
                fd[1] = sc_wrap_pi(pp.az_rad - pm.az_rad) / (2 * h);
                fd[2] = (pp.el_rad - pm.el_rad) / (2 * h);
                /*
                 * h = 1 ms: truncation h^2 |R'''| / 6 ~ 1e-7 m/s (|R'''| <
                 * v^3 / rho^2); rounding 1e-9 m / 2 ms = 5e-7 m/s, 1e-15 rad
                 * / 2 ms = 5e-13 rad/s.  Tolerances 1e-5 m/s (2e-9 of the
                 * 6 km/s range rate) and 1e-10 rad/s (1e-8 of the angle
                 * rates); the light-time factors themselves are 2.5e-5, so
                 * an inexact rate would fail.
                 */
                wr = fmax(wr, fabs(p.rate[0] - fd[0]));
                wa = fmax(wa, fmax(fabs(p.rate[1] - fd[1]), fabs(p.rate[2] - fd[2])));
                TU_CLOSE(p.rate[0], fd[0], 1e-5);
                for (i = 1; i < 3; i++)
                    TU_CLOSE(p.rate[i], fd[i], 1e-10);
            }
    printf("  rates vs FD: max |d Rdot| %.2e m/s, |d angle rate| %.2e rad/s\n", wr, wa);
}

/* ---- 4. one event, three tags ------------------------------------------- */

static void
test_tag_consistency(void **state)
{
    static leo_case c;
    sc_obs_config oc;
    double tags[3] = {-100.0, 0.0, 150.0}, wr = 0, wa = 0, wt = 0;
    int k, ref;
    (void)state;
    leo_setup(&c, 0);
    for (k = 0; k < 3; k++) {
        sc_obs_pred pr, q;
        sc_obs_defaults(&oc);
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, tags[k], 0, &pr), SC_OK);
        for (ref = 1; ref < 3; ref++) {
            oc.tag_ref = (sc_timetag_ref)ref;
            assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr,
                                            ref == SC_TAG_TRANSMIT ? pr.t_transmit_s
                                                                   : pr.t_bounce_s, 0, &q),
                             SC_OK);
            /*
             * The iteration leaves < 1e-16 s per leg and evaluates the
             * satellite within tol_s = 1e-12 s of the solution (7.6e-9 m
             * along the track): 1e-7 m in range, 1e-13 rad in angle.
             * Times: the tags passed on carry their double rounding
             * (2.8e-14 s at 150 s): 1e-13 s.
             */
            wr = fmax(wr, fabs(q.range_m - pr.range_m));
            wa = fmax(wa, fmax(fabs(sc_wrap_pi(q.az_rad - pr.az_rad)), fabs(q.el_rad - pr.el_rad)));
            wt = fmax(wt, fmax(fabs(q.t_receive_s - pr.t_receive_s),
                               fmax(fabs(q.t_bounce_s - pr.t_bounce_s),
                                    fabs(q.t_transmit_s - pr.t_transmit_s))));
            TU_CLOSE(q.range_m, pr.range_m, 1e-7);
            TU_CLOSE(sc_wrap_pi(q.az_rad - pr.az_rad), 0.0, 1e-13);
            TU_CLOSE(q.el_rad, pr.el_rad, 1e-13);
            TU_CLOSE(q.t_receive_s, pr.t_receive_s, 1e-13);
            TU_CLOSE(q.t_bounce_s, pr.t_bounce_s, 1e-13);
            TU_CLOSE(q.t_transmit_s, pr.t_transmit_s, 1e-13);
        }
    }
    printf("  three tags: max |dR| %.2e m, |dangle| %.2e rad, |dt| %.2e s\n", wr, wa, wt);
}

/* ---- 5. bad input -------------------------------------------------------- */

static void
test_bad_input(void **state)
{
    static leo_case c;
    sc_obs_config oc;
    sc_obs_pred p, sentinel;
    int ref;
    (void)state;
    leo_setup(&c, 0);
    memset(&sentinel, 0x5a, sizeof sentinel);
    p = sentinel;
    sc_obs_defaults(&oc);
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, NAN, 0, &p), SC_EINVAL);
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, INFINITY, 0, &p), SC_EDOMAIN);
    for (ref = 0; ref < 3; ref++) {
        oc.tag_ref = (sc_timetag_ref)ref;
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 300.0, 0, &p), SC_EDOMAIN);
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, -300.0, 0, &p), SC_EDOMAIN);
    }
    /* the bounce of a reception tag 1 ms after the end is still inside */
    oc.tag_ref = SC_TAG_RECEIVE;
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 200.001, 0, &p), SC_OK);
    p = sentinel;
    /* a transmission tag just after the end cannot bounce inside it */
    oc.tag_ref = SC_TAG_TRANSMIT;
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 199.999, 0, &p), SC_EDOMAIN);
    /* partials w.r.t. X0 need the STM (a numerical trajectory without it;
     * the analytic two-body one always has it); rates do not */
    oc.tag_ref = SC_TAG_RECEIVE;
    {
        sc_prop_config pc;
        sc_traj tr;
        sc_prop_defaults(&pc);
        pc.with_stm = 0;
        assert_int_equal(sc_traj_init(&tr, g_nodes2, NODES), SC_OK);
        assert_int_equal(sc_propagate(&pc, zero_accel, NULL, c.x0, 0.0, -1.0, 1.0, &tr), SC_OK);
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &tr, 0.0, SC_OBS_WANT_PARTIALS, &p),
                         SC_EINVAL);
        assert_memory_equal(&p, &sentinel, sizeof p);
        assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &tr, 0.0, SC_OBS_WANT_RATES, &p),
                         SC_OK);
        p = sentinel;
    }
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 0.0, 7, &p), SC_EINVAL);
    oc.tag_ref = (sc_timetag_ref)5;
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 0.0, 0, &p), SC_EINVAL);
    sc_obs_defaults(&oc);
    oc.max_iter = 1;   /* one iteration cannot meet 1e-12 s */
    assert_int_equal(sc_obs_predict(&oc, &c.st, &c.fr, &c.tr, 0.0, 0, &p), SC_ENOCONV);
    assert_int_equal(sc_obs_predict(NULL, &c.st, &c.fr, &c.tr, 0.0, 0, &p), SC_EINVAL);
    /* outputs untouched on error */
    assert_memory_equal(&p, &sentinel, sizeof p);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_form_uniform_motion),
        cmocka_unit_test(test_rotating_station_first_order),
        cmocka_unit_test(test_partials_fd),
        cmocka_unit_test(test_rates_fd),
        cmocka_unit_test(test_tag_consistency),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
