/*
 * test_frames.c - WGS-84 geodesy, station frame, range/azimuth/elevation,
 * the instant inertial frame.
 *
 * Independent answers: the reference CSVs made with pymap3d 3.2.0, pyerfa
 * and skyfield 1.55 (tests/data/REFERENCE-ORIGIN.md); ERFA's one-call
 * GCRS->ITRS matrix eraC2t06a (a different route from the X, Y, s series
 * and the interpolation in frames.c); hand-worked unit vectors; central
 * finite differences; closed-form spherical geometry.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <erfa.h>
#include <erfam.h>

#include "selfcal/selfcal.h"
#include "testutil.h"

#define D2R SC_DEG_RAD

static double
norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static double
dist3(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return norm3(d);
}

/* angle (rad) between two vectors, stable for tiny angles */
static double
angle3(const double a[3], const double b[3])
{
    double c[3];
    eraPxp((double *)a, (double *)b, c);
    return atan2(norm3(c), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* angle (rad) of the rotation a b' */
static double
rot_angle(double a[3][3], double b[3][3])
{
    double bt[3][3], r[3][3], w[3];
    eraTr(b, bt);
    eraRxr(a, bt, r);
    eraRm2v(r, w);
    return norm3(w);
}

/* split a CSV line into at most n doubles; returns how many were read */
static int
csv_doubles(char *line, double *v, int n)
{
    int k = 0;
    char *p = line, *end;
    while (k < n) {
        v[k] = strtod(p, &end);
        if (end == p)
            break;
        k++;
        if (*end != ',')
            break;
        p = end + 1;
    }
    return k;
}

/* ------------------------------------------------------------------------ */
/* geodesy */

static void
test_geodetic_roundtrip_grid(void **state)
{
    static const double h_m[] = {-1000.0, 0.0, 50.0, 8848.86, 4.0e5, 2.0e6};
    double worst = 0.0;
    int i, ilat, ilon;
    (void)state;
    for (i = 0; i < (int)(sizeof h_m / sizeof h_m[0]); i++) {
        for (ilat = -18; ilat <= 18; ilat++) {
            for (ilon = -12; ilon <= 12; ilon++) {
                /* poles, the equator, +-180 (antimeridian) and an offset
                 * so that not every point is a round angle */
                double lat = ilat * 5.0 * D2R + (abs(ilat) == 18 ? 0.0 : 1e-3);
                double lon = ilon * 15.0 * D2R, r[3], r2[3], e[3], la, lo, h;
                assert_int_equal(sc_geodetic_to_ecef(lat, lon, h_m[i], r), SC_OK);
                /* the same call as eraGd2gc: identical */
                assert_int_equal(eraGd2gc(ERFA_WGS84, lon, lat, h_m[i], e), 0);
                assert_memory_equal(r, e, sizeof r);
                assert_int_equal(sc_ecef_to_geodetic(r, &la, &lo, &h), SC_OK);
                assert_true(la >= -SC_PI / 2 && la <= SC_PI / 2);
                assert_true(lo > -SC_PI && lo <= SC_PI);
                assert_int_equal(sc_geodetic_to_ecef(la, lo, h, r2), SC_OK);
                if (dist3(r, r2) > worst)
                    worst = dist3(r, r2);
                /* required: below 0.1 mm everywhere */
                tu_close(dist3(r, r2), 0.0, 1e-4, "geodetic round trip (m)");
                tu_close(h, h_m[i], 1e-4, "height after round trip (m)");
            }
        }
    }
    print_message("geodetic round trip: max %.3e m\n", worst);
}

static void
test_geodetic_csv(void **state)
{
    FILE *fp = fopen("data/geodetic_to_ecef.csv", "r");
    char line[512];
    int rows = 0;
    double worst = 0.0;
    (void)state;
    assert_non_null(fp);
    while (fgets(line, sizeof line, fp)) {
        double v[9], r[3], la, lo, h;
        if (line[0] == '#' || csv_doubles(line, v, 9) != 9)
            continue;
        assert_int_equal(sc_geodetic_to_ecef(v[0] * D2R, v[1] * D2R, v[2], r), SC_OK);
        /* pymap3d's x, y, z: the file measures ERFA - pymap3d below 9.3e-10
         * m; one ulp of the degree -> radian conversion adds 7e-10 m */
        tu_close(r[0], v[3], 2e-9, "x vs pymap3d (m)");
        tu_close(r[1], v[4], 2e-9, "y vs pymap3d (m)");
        tu_close(r[2], v[5], 2e-9, "z vs pymap3d (m)");
        if (dist3(r, v + 3) > worst)
            worst = dist3(r, v + 3);
        /* and back from pymap3d's point: h to 1e-8 m, lat to 1e-8 m on the
         * ground (2e-15 rad); lon only where defined (off the poles) */
        assert_int_equal(sc_ecef_to_geodetic(v + 3, &la, &lo, &h), SC_OK);
        tu_close(h, v[2], 1e-8, "h from pymap3d's ECEF (m)");
        tu_close(la, v[0] * D2R, 2e-15, "lat from pymap3d's ECEF (rad)");
        if (fabs(v[0]) < 89.0)
            tu_close(sc_wrap_pi(lo - v[1] * D2R), 0.0, 2e-15, "lon from pymap3d's ECEF (rad)");
        rows++;
    }
    fclose(fp);
    assert_int_equal(rows, 22);
    print_message("geodetic vs pymap3d: max %.3e m over %d points\n", worst, rows);
}

static void
test_geodetic_invalid(void **state)
{
    double r[3] = {1, 2, 3}, la, lo, h, c[3] = {10.0, 0.0, 0.0};
    (void)state;
    assert_int_equal(sc_geodetic_to_ecef(NAN, 0, 0, r), SC_EINVAL);
    assert_int_equal(sc_geodetic_to_ecef(0, 0, NAN, r), SC_EINVAL);
    assert_int_equal(sc_geodetic_to_ecef(SC_PI / 2 + 1e-9, 0, 0, r), SC_EINVAL);
    assert_int_equal(sc_ecef_to_geodetic(c, &la, &lo, &h), SC_EINVAL);
    c[0] = NAN;
    assert_int_equal(sc_ecef_to_geodetic(c, &la, &lo, &h), SC_EINVAL);
}

/* ------------------------------------------------------------------------ */
/* station frame, range / azimuth / elevation */

static void
test_station_axes(void **state)
{
    sc_station st;
    const double lat = 40.0 * D2R, lon = 116.0 * D2R;
    /* hand-worked unit vectors at (lat, lon) */
    const double n[3] = {-sin(lat) * cos(lon), -sin(lat) * sin(lon), cos(lat)};
    const double u[3] = {cos(lat) * cos(lon), cos(lat) * sin(lon), sin(lat)};
    const double e[3] = {-sin(lon), cos(lon), 0.0};
    const double *axis[3] = {n, u, e};
    double c[3], det;
    int i, j;
    (void)state;
    assert_int_equal(sc_station_init(&st, lat, lon, 50.0, 0.0, 0.0), SC_OK);
    for (j = 0; j < 3; j++)
        for (i = 0; i < 3; i++)
            TU_CLOSE(st.r_lp[i][j], axis[j][i], 2e-16);
    /* right-handed: north x up = east */
    eraPxp((double *)n, (double *)u, c);
    for (i = 0; i < 3; i++)
        TU_CLOSE(c[i], e[i], 2e-16);
    det = st.r_lp[0][0] * (st.r_lp[1][1] * st.r_lp[2][2] - st.r_lp[2][1] * st.r_lp[1][2]) -
          st.r_lp[0][1] * (st.r_lp[1][0] * st.r_lp[2][2] - st.r_lp[2][0] * st.r_lp[1][2]) +
          st.r_lp[0][2] * (st.r_lp[1][0] * st.r_lp[2][1] - st.r_lp[2][0] * st.r_lp[1][1]);
    TU_CLOSE(det, 1.0, 1e-15);
}

/*
 * issue 14, defect 15: a station at a pole has no north (frames.h
 * sc_station_init note 3).  It was accepted, with "north" taken from the
 * longitude given, and the estimator's verdict on the azimuth zero (an
 * Earth rotation there) left to rounding: rc 4 at the north pole, rc 0
 * with rcond 1.5e-14 and sigma A0 184 mrad at the south.  Both poles, and
 * a vertical deflected onto one, are refused alike; 1e-9 rad (6.4 mm)
 * off the axis the frame is defined, right-handed, up along the axis.
 */
static void
test_station_poles(void **state)
{
    static const double off[] = {0.0, 1e-13, 5e-13};   /* rad from the pole */
    sc_station st;
    int k, s;
    (void)state;
    for (s = -1; s <= 1; s += 2)
        for (k = 0; k < 3; k++) {
            double lat = s * (SC_PI / 2 - off[k]), lon;
            for (lon = -3.0; lon <= 3.0; lon += 1.5)
                if (sc_station_init(&st, lat, lon, 2800.0, 0.0, 0.0) != SC_EINVAL) {
                    fprintf(stderr, "pole %+d, %g rad off, lon %g: accepted\n", s, off[k],
                            lon);
                    fail();
                }
            assert_int_equal(sc_station_init(&st, lat, 0.3, 0.0, 0.0, 1e-5), SC_EINVAL);
        }
    /* a vertical deflected onto the pole (lat + xi = pi/2) */
    assert_int_equal(sc_station_init(&st, SC_PI / 2 - 1e-5, 0.3, 0.0, 1e-5, 0.0), SC_EINVAL);
    for (s = -1; s <= 1; s += 2) {
        double lat = s * (SC_PI / 2 - 1e-9), det;
        assert_int_equal(sc_station_init(&st, lat, 0.3, 2800.0, 0.0, 0.0), SC_OK);
        TU_CLOSE(st.r_lp[2][1], (double)s, 1e-15);            /* up = +-z */
        TU_CLOSE(fabs(st.r_lp[2][0]), 1e-9, 1e-15);           /* north ~ horizontal */
        det = st.r_lp[0][0] * (st.r_lp[1][1] * st.r_lp[2][2] - st.r_lp[2][1] * st.r_lp[1][2]) -
              st.r_lp[0][1] * (st.r_lp[1][0] * st.r_lp[2][2] - st.r_lp[2][0] * st.r_lp[1][2]) +
              st.r_lp[0][2] * (st.r_lp[1][0] * st.r_lp[2][1] - st.r_lp[2][0] * st.r_lp[1][1]);
        TU_CLOSE(det, 1.0, 1e-15);
    }
}

/* target = station + d * hand-worked axis; expected R, A, E by hand */
static void
test_cardinal_directions(void **state)
{
    sc_station st;
    const double lat = 40.0 * D2R, lon = 116.0 * D2R, d = 1000.0;
    const double n[3] = {-sin(lat) * cos(lon), -sin(lat) * sin(lon), cos(lat)};
    const double u[3] = {cos(lat) * cos(lon), cos(lat) * sin(lon), sin(lat)};
    const double e[3] = {-sin(lon), cos(lon), 0.0};
    static const struct {
        const char *name;
        double cn, cu, ce, az, el;
    } c[] = {
        {"north", 1, 0, 0, 0.0, 0.0},
        {"east", 0, 0, 1, SC_PI / 2, 0.0},
        {"south", -1, 0, 0, SC_PI, 0.0},
        {"west", 0, 0, -1, 3 * SC_PI / 2, 0.0},
        {"zenith", 0, 1, 0, 0.0, SC_PI / 2},
        {"north-east up 45", 0.5, 0.70710678118654752440, 0.5, SC_PI / 4, SC_PI / 4},
    };
    size_t k;
    (void)state;
    assert_int_equal(sc_station_init(&st, lat, lon, 50.0, 0.0, 0.0), SC_OK);
    for (k = 0; k < sizeof c / sizeof c[0]; k++) {
        double tgt[3], x[3], back[3], R, A, E;
        int i;
        for (i = 0; i < 3; i++)
            tgt[i] = st.r_ecef_m[i] + d * (c[k].cn * n[i] + c[k].cu * u[i] + c[k].ce * e[i]);
        sc_station_ecef_to_nue(&st, tgt, x);
        /* ECEF coordinates near 6.4e6 m carry ulp 9.3e-10 m: 4e-9 m allowed,
         * i.e. 4e-12 rad at 1 km */
        TU_CLOSE(x[0], d * c[k].cn, 4e-9);
        TU_CLOSE(x[1], d * c[k].cu, 4e-9);
        TU_CLOSE(x[2], d * c[k].ce, 4e-9);
        assert_int_equal(sc_nue_to_rae(x, &R, &A, &E), SC_OK);
        TU_CLOSE(R, d, 4e-9);
        if (c[k].el < SC_PI / 2)   /* azimuth is undefined at the zenith */
            TU_CLOSE(sc_wrap_pi(A - c[k].az), 0.0, 4e-12);
        TU_CLOSE(E, c[k].el, 4e-12);
        assert_true(A >= 0.0 && A < SC_2PI);
        sc_station_nue_to_ecef(&st, x, back);
        TU_CLOSE(dist3(back, tgt), 0.0, 4e-9);
    }
    /* exactly at the zenith the azimuth is reported as 0 */
    {
        double z[3] = {0.0, 5.0, 0.0}, R, A, E, dd[3][3];
        assert_int_equal(sc_nue_to_rae(z, &R, &A, &E), SC_OK);
        assert_true(A == 0.0 && E == SC_PI / 2 && R == 5.0);
        assert_int_equal(sc_rae_partials(z, dd), SC_EINVAL);
        z[1] = 0.0;
        assert_int_equal(sc_nue_to_rae(z, &R, &A, &E), SC_EINVAL);
    }
}

static void
test_azimuth_wrap(void **state)
{
    double x[3], R, A, E;
    int i;
    (void)state;
    /* just west of north: 2pi - 1e-9, never negative, never 2pi */
    x[0] = 1e6; x[1] = 1e5; x[2] = -1e-3;
    assert_int_equal(sc_nue_to_rae(x, &R, &A, &E), SC_OK);
    TU_CLOSE(A, SC_2PI - 1e-9, 1e-15);
    assert_true(A < SC_2PI);
    x[2] = 1e-3;
    assert_int_equal(sc_nue_to_rae(x, &R, &A, &E), SC_OK);
    TU_CLOSE(A, 1e-9, 1e-22);
    x[2] = -0.0;   /* due north with a negative zero: 0, not 2pi */
    assert_int_equal(sc_nue_to_rae(x, &R, &A, &E), SC_OK);
    assert_true(A == 0.0 && !signbit(A));
    /* wrap helpers: ranges and the boundaries */
    TU_CLOSE(sc_wrap_pi(SC_PI), SC_PI, 0.0);
    TU_CLOSE(sc_wrap_pi(-SC_PI), SC_PI, 0.0);
    TU_CLOSE(sc_wrap_pi(3 * SC_PI), SC_PI, 1e-15);
    TU_CLOSE(sc_wrap_pi(SC_2PI - 1e-9), -1e-9, 1e-15);
    TU_CLOSE(sc_wrap_2pi(-1e-9), SC_2PI - 1e-9, 1e-15);
    TU_CLOSE(sc_wrap_2pi(SC_2PI), 0.0, 0.0);
    assert_true(sc_wrap_2pi(-1e-20) < SC_2PI);
    for (i = -1000; i <= 1000; i++) {
        double a = i * 0.0317, w2 = sc_wrap_2pi(a), w1 = sc_wrap_pi(a);
        assert_true(w2 >= 0.0 && w2 < SC_2PI);
        assert_true(w1 > -SC_PI && w1 <= SC_PI);
        /* same angle: the wrap differs from a by whole turns only */
        TU_CLOSE(sin(w2), sin(a), 1e-13);
        TU_CLOSE(cos(w1), cos(a), 1e-13);
    }
}

static void
test_aer_csv(void **state)
{
    FILE *fp = fopen("data/ecef_to_aer_nue.csv", "r");
    char line[1024];
    int rows = 0;
    double wr = 0, wa = 0, we = 0, wn = 0;
    (void)state;
    assert_non_null(fp);
    while (fgets(line, sizeof line, fp)) {
        double v[21], x[3], R, A, E, dA, dE;
        sc_station st;
        if (line[0] == '#' || csv_doubles(line, v, 21) != 21)
            continue;
        assert_int_equal(sc_station_init(&st, v[1] * D2R, v[2] * D2R, v[3], 0, 0), SC_OK);
        sc_station_ecef_to_nue(&st, v + 7, x);
        /* pymap3d's ENU components (no 1 mm cut-off there): differences in
         * the rotation's rounding, ~ulp(3e6 m) = 5e-10 m per term */
        tu_close(x[0], v[15], 1e-8, "north vs pymap3d (m)");
        tu_close(x[1], v[16], 1e-8, "up vs pymap3d (m)");
        tu_close(x[2], v[17], 1e-8, "east vs pymap3d (m)");
        if (fabs(x[0] - v[15]) > wn) wn = fabs(x[0] - v[15]);
        if (fabs(x[1] - v[16]) > wn) wn = fabs(x[1] - v[16]);
        if (fabs(x[2] - v[17]) > wn) wn = fabs(x[2] - v[17]);
        assert_int_equal(sc_nue_to_rae(x, &R, &A, &E), SC_OK);
        /* skyfield (exact columns): the file measures skyfield - pymap3d at
         * |dR| <= 1.7e-8 m, |dA cosE| and |dE| <= 8e-15 rad away from the
         * cut-off cases; we allow 2e-8 m and 2e-14 rad */
        dA = sc_wrap_pi(A - v[19]) * cos(E);
        dE = E - v[20];
        tu_close(R, v[18], 2e-8, "range vs skyfield (m)");
        tu_close(dA, 0.0, 2e-14, "az*cosE vs skyfield (rad)");
        tu_close(dE, 0.0, 2e-14, "el vs skyfield (rad)");
        assert_true(A >= 0.0 && A < SC_2PI);
        if (fabs(R - v[18]) > wr) wr = fabs(R - v[18]);
        if (fabs(dA) > wa) wa = fabs(dA);
        if (fabs(dE) > we) we = fabs(dE);
        rows++;
    }
    fclose(fp);
    assert_int_equal(rows, 50);
    print_message("aer vs skyfield: max dR %.3e m, dA cosE %.3e rad, dE %.3e rad; "
                  "nue vs pymap3d %.3e m\n", wr, wa, we, wn);
}

static void
test_rae_roundtrip(void **state)
{
    int i, j;
    (void)state;
    for (i = 0; i < 37; i++) {
        for (j = -9; j <= 9; j++) {
            double R = 2e5 + i * 1e5, A = i * 10.0 * D2R, E = j * 9.999 * D2R;
            double x[3], R2, A2, E2;
            sc_rae_to_nue(R, A, E, x);
            assert_int_equal(sc_nue_to_rae(x, &R2, &A2, &E2), SC_OK);
            /* a few ulps of R and of the angles */
            tu_close(R2, R, 4 * 2.2e-16 * R, "R round trip (m)");
            tu_close(sc_wrap_pi(A2 - A) * cos(E), 0.0, 1e-15, "A round trip (rad)");
            tu_close(E2, E, 1e-15, "E round trip (rad)");
        }
    }
}

static void
test_rae_partials_fd(void **state)
{
    static const double pts[][3] = {
        {7e5, 3e5, 2e5}, {-1e5, 8e5, 4e4}, {3e5, -2e4, -9e5}, {1e3, 2e6, -1e3},
        {-5e5, 1e5, -1e2}, {1e6, 0.0, 1e-1},
    };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        double d[3][3], worst = 0.0;
        int i, j;
        assert_int_equal(sc_rae_partials(pts[k], d), SC_OK);
        for (j = 0; j < 3; j++) {
            double xp[3], xm[3], a[3], b[3], rho = hypot(pts[k][0], pts[k][2]);
            /* step 1e-6 of the horizontal distance: truncation (h/rho)^2 ~
             * 1e-12 relative, rounding eps*pi/h */
            double h = 1e-6 * rho;
            memcpy(xp, pts[k], sizeof xp);
            memcpy(xm, pts[k], sizeof xm);
            xp[j] += h;
            xm[j] -= h;
            assert_int_equal(sc_nue_to_rae(xp, &a[0], &a[1], &a[2]), SC_OK);
            assert_int_equal(sc_nue_to_rae(xm, &b[0], &b[1], &b[2]), SC_OK);
            a[1] = sc_wrap_pi(a[1] - b[1]);   /* azimuth difference across 0 */
            b[1] = 0.0;
            for (i = 0; i < 3; i++) {
                double fd = (a[i] - b[i]) / (2 * h);
                /* scale of row i: 1 for R, 1/rho for the angles; rounding of
                 * the difference is 2 eps * (value ~ 2pi, or R) / (2h) */
                double scale = i == 0 ? 1.0 : 1.0 / rho;
                double tol = 1e-9 * scale + 2.2e-16 * (i == 0 ? 2 * norm3(pts[k]) : 8.0) / (2 * h);
                tu_close(d[i][j], fd, tol, "rae partial vs central difference");
                if (fabs(d[i][j] - fd) / scale > worst)
                    worst = fabs(d[i][j] - fd) / scale;
            }
        }
    }
}

/* ------------------------------------------------------------------------ */
/* deflection of the vertical */

static void
test_deflection(void **state)
{
    sc_station g, a;
    double up_g[3], up_a[3], ang;
    const double xi = 12.0 * SC_ARCSEC_RAD, eta = -7.0 * SC_ARCSEC_RAD;
    int i;
    (void)state;
    /* pure xi: the vertical turns in the meridian, by exactly xi */
    assert_int_equal(sc_station_init(&g, 40 * D2R, 116 * D2R, 50, 0, 0), SC_OK);
    assert_int_equal(sc_station_init(&a, 40 * D2R, 116 * D2R, 50, xi, 0), SC_OK);
    for (i = 0; i < 3; i++) {
        up_g[i] = g.r_lp[i][1];
        up_a[i] = a.r_lp[i][1];
    }
    ang = angle3(up_g, up_a);
    /* 1e-17: the rounding of latitudes near 0.7 rad is 1.1e-16 rad, but xi
     * is added once and the atan2 angle is accurate to an ulp of 6e-5 */
    tu_close(ang, xi, 1e-17 + 1e-16 * 0.7, "up tilt, pure xi (rad)");
    /* the station's position does not move: the deflection turns axes only */
    TU_CLOSE(dist3(a.r_ecef_m, g.r_ecef_m), 0.0, 0.0);
    /* pure eta on the equator: by exactly eta, toward the east */
    assert_int_equal(sc_station_init(&g, 0, 116 * D2R, 50, 0, 0), SC_OK);
    assert_int_equal(sc_station_init(&a, 0, 116 * D2R, 50, 0, eta), SC_OK);
    for (i = 0; i < 3; i++) {
        up_g[i] = g.r_lp[i][1];
        up_a[i] = a.r_lp[i][1];
    }
    tu_close(angle3(up_g, up_a), fabs(eta), 2e-16, "up tilt, pure eta (rad)");
    /* its east component is sin(eta); 4e-16: rounding of a dot product of
     * unit vectors */
    TU_CLOSE(up_a[0] * g.r_lp[0][2] + up_a[1] * g.r_lp[1][2] + up_a[2] * g.r_lp[2][2],
             sin(eta), 4e-16);
    /* both at 40 N: the tilt is the spherical distance between (lat, lon)
     * and (lat + xi, lon + eta / cos lat) (haversine, closed form), which is
     * sqrt(xi^2 + eta^2) to second order (relative xi tan(lat) / 2 = 2.4e-5) */
    {
        const double lat = 40 * D2R, lon = 116 * D2R, la = lat + xi, dl = eta / cos(lat);
        double hav = 2 * asin(sqrt(pow(sin(xi / 2), 2) + cos(lat) * cos(la) * pow(sin(dl / 2), 2)));
        assert_int_equal(sc_station_init(&g, lat, lon, 50, 0, 0), SC_OK);
        assert_int_equal(sc_station_init(&a, lat, lon, 50, xi, eta), SC_OK);
        for (i = 0; i < 3; i++) {
            up_g[i] = g.r_lp[i][1];
            up_a[i] = a.r_lp[i][1];
        }
        ang = angle3(up_g, up_a);
        /* each axis component carries ~1.1e-16 of rounding; the angle
         * between two such unit vectors up to ~3e-16 */
        tu_close(ang, hav, 3e-16, "up tilt vs haversine (rad)");
        tu_close_rel(ang, hypot(xi, eta), 3e-5, 0.0, "up tilt vs sqrt(xi^2+eta^2)");
    }
    /* Laplace's equation: a target on the horizon seen in the astronomical
     * frame has its azimuth changed by eta tan(lat) (Torge, Geodesy 6.1);
     * the neglected term (xi sinA - eta cosA) tan E is second order: the
     * target on the geodetic horizon sits at E ~ eta in the astronomical
     * frame, so ~ eta^2 = 1.2e-9 rad against the 2.8e-5 rad effect */
    {
        static const double az[] = {30.0, 135.0, 250.0};
        int k;
        assert_int_equal(sc_station_init(&g, 40 * D2R, 116 * D2R, 50, 0, 0), SC_OK);
        assert_int_equal(sc_station_init(&a, 40 * D2R, 116 * D2R, 50, 0, eta), SC_OK);
        for (k = 0; k < 3; k++) {
            double x[3], tgt[3], xa[3], R, A, E;
            sc_rae_to_nue(1e5, az[k] * D2R, 0.0, x);
            sc_station_nue_to_ecef(&g, x, tgt);
            sc_station_ecef_to_nue(&a, tgt, xa);
            assert_int_equal(sc_nue_to_rae(xa, &R, &A, &E), SC_OK);
            tu_close(sc_wrap_pi(A - az[k] * D2R), eta * tan(40 * D2R), 2 * eta * eta,
                     "Laplace azimuth change (rad)");
        }
    }
    assert_int_equal(sc_station_init(&a, SC_PI / 2, 0, 0, 0, eta), SC_EINVAL);
    assert_int_equal(sc_station_init(&a, 0.5, 0, 0, NAN, 0), SC_EINVAL);
}

/* ------------------------------------------------------------------------ */
/* instant inertial frame */

#define T0_ISO "2026-03-01T04:00:00Z"

typedef struct {
    double tt1, tt2, ut1, ut2;   /* T0 as TT and UT1 two-part JDs via ERFA */
} erfa_t0;

/* T0's TT and UT1 from ERFA's own UTC handling (eraUtctai, eraUtcut1) */
static void
erfa_epoch_day(int day, double dut1, erfa_t0 *e)
{
    double u1, u2, a1, a2;
    assert_int_equal(eraDtf2d("UTC", 2026, 3, day, 4, 0, 0.0, &u1, &u2), 0);
    assert_true(eraUtctai(u1, u2, &a1, &a2) >= 0);
    assert_int_equal(eraTaitt(a1, a2, &e->tt1, &e->tt2), 0);
    assert_true(eraUtcut1(u1, u2, dut1, &e->ut1, &e->ut2) >= 0);
}

/* M(t) = C(t) C(T0)' with C from eraC2t06a, the one-call IAU 2006/2000A
 * GCRS->ITRS matrix (NPB matrix route, not the X, Y, s series) */
static void
erfa_m(const erfa_t0 *e, double t, double xp, double yp, double m[3][3])
{
    double c0[3][3], c[3][3], c0t[3][3];
    eraC2t06a(e->tt1, e->tt2, e->ut1, e->ut2, xp, yp, c0);
    eraC2t06a(e->tt1, e->tt2 + t / 86400.0, e->ut1, e->ut2 + t / 86400.0, xp, yp, c);
    eraTr(c0, c0t);
    eraRxr(c, c0t, m);
}

static void
erfa_epoch(double dut1, erfa_t0 *e)
{
    erfa_epoch_day(1, dut1, e);
}

/* the frame at 2026-03-<day>T04:00:00 UTC */
static void
make_frame_day(int day, sc_iframe *f, sc_iframe_model model, double dut1, double xp,
               double yp, double t_begin, double t_end)
{
    sc_epoch t0;
    char iso[32];
    snprintf(iso, sizeof iso, "2026-03-%02dT04:00:00Z", day);
    assert_int_equal(sc_time_from_iso(NULL, iso, &t0), SC_OK);
    assert_int_equal(sc_iframe_init(f, NULL, t0, dut1, xp, yp, model, t_begin, t_end), SC_OK);
}

static void
make_frame(sc_iframe *f, sc_iframe_model model, double dut1, double xp, double yp,
           double t_begin, double t_end)
{
    sc_epoch t0;
    assert_int_equal(sc_time_from_iso(NULL, T0_ISO, &t0), SC_OK);
    assert_int_equal(sc_iframe_init(f, NULL, t0, dut1, xp, yp, model, t_begin, t_end), SC_OK);
}

static void
test_iframe_identity_at_t0(void **state)
{
    sc_iframe f;
    double m[3][3], md[3][3], c0[3][3], c[3][3];
    erfa_t0 e;
    int i, j;
    (void)state;
    make_frame(&f, SC_IFRAME_ERFA, -0.05, 0.1 * SC_ARCSEC_RAD, 0.39 * SC_ARCSEC_RAD, -600, 600);
    assert_int_equal(sc_iframe_to_itrs(&f, 0.0, m, md), SC_OK);
    /* C0 C0' = I up to the rounding of unit dot products: 1e-15 */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            TU_CLOSE(m[i][j], i == j ? 1.0 : 0.0, 1e-15);
    /* C(T0) against eraC2t06a (TT, UT1 through ERFA's own time routines):
     * the two ERFA routes agree to ~1e-14 rad (X, Y via series vs NPB) */
    erfa_epoch(-0.05, &e);
    eraC2t06a(e.tt1, e.tt2, e.ut1, e.ut2, 0.1 * SC_ARCSEC_RAD, 0.39 * SC_ARCSEC_RAD, c);
    sc_iframe_gcrs_matrix(&f, c0);
    print_message("C(T0) vs eraC2t06a: %.3e rad\n", rot_angle(c0, c));
    tu_close(rot_angle(c0, c), 0.0, 1e-13, "C(T0) vs eraC2t06a (rad)");
}

/* four T0s over half a month, so that the fortnightly nutation (the
 * largest curvature of X, Y at this node spacing) is seen at every phase */
static void
test_iframe_vs_erfa(void **state)
{
    static const int days[] = {1, 4, 8, 11};
    const double xp = 0.105079 * SC_ARCSEC_RAD, yp = 0.389075 * SC_ARCSEC_RAD, dut1 = 0.08;
    double worst_in = 0.0, worst_out = 0.0, t;
    size_t d;
    (void)state;
    for (d = 0; d < sizeof days / sizeof days[0]; d++) {
        sc_iframe f, g;
        erfa_t0 e;
        erfa_epoch_day(days[d], dut1, &e);
        make_frame_day(days[d], &f, SC_IFRAME_ERFA, dut1, xp, yp, -86400.0, 86400.0);
        make_frame_day(days[d], &g, SC_IFRAME_ERFA, dut1, xp, yp, -900.0, 900.0);
        for (t = -86400.0; t <= 86400.0; t += 613.7) {
            double m[3][3], w[3][3], a;
            erfa_m(&e, t, xp, yp, w);
            assert_int_equal(sc_iframe_to_itrs(&f, t, m, NULL), SC_OK);
            a = rot_angle(m, w);
            /* the requirement: interpolation error below 1e-12 rad */
            tu_close(a, 0.0, 1e-12, "M(t) interpolated vs eraC2t06a (rad)");
            if (a > worst_in)
                worst_in = a;
            if (t >= g.t_begin_s && t <= g.t_begin_s + (g.n_nodes - 1) * g.node_step_s)
                continue;
            assert_int_equal(sc_iframe_to_itrs(&g, t, m, NULL), SC_OK);
            a = rot_angle(m, w);
            /* direct evaluation: the same ERFA series; only rounding, which
             * depends on how the JDs are split, mostly eraEra00's: 0.0027378
             * x 9500 days = 26 turns, the sum with the day fraction (27
             * turns) and 2 pi times it (175 rad) each hold half an ulp:
             * 1.1e-14 + 1.1e-14 + 1.4e-14 rad = 3.6e-14 rad per ERA, and M
             * has two (t and T0), so 8e-14 rad (0.6 nm at 7000 km) */
            tu_close(a, 0.0, 8e-14, "M(t) direct vs eraC2t06a (rad)");
            if (a > worst_out)
                worst_out = a;
        }
    }
    print_message("M(t) vs eraC2t06a over +-1 day, 4 T0s: in span %.3e rad, outside %.3e rad\n",
                  worst_in, worst_out);
}

/* fourth-order central difference of M (or of the station position) with
 * step h: truncation h^4 |f^(5)| / 30 = h^4 omega^5 / 30 (2e-17 /s for
 * h = 20 s), rounding 18 eps_f / (12 h); eps_f is ~2e-16 for the
 * interpolated M (ERA linear in t) but ~2.5e-14 rad outside the table,
 * where eraEra00 rounds the product of 9500 days and its rate (measured
 * 7e-15..2e-14 rad): 1.9e-15 /s for h = 20 s */
#define FD_STEP_S 20.0

static void
m_fd(const sc_iframe *f, double t, double d[3][3])
{
    double a[4][3][3];
    static const double off[4] = {-2, -1, 1, 2};
    int k, i, j;
    for (k = 0; k < 4; k++)
        assert_int_equal(sc_iframe_to_itrs(f, t + off[k] * FD_STEP_S, a[k], NULL), SC_OK);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            d[i][j] = (8 * (a[2][i][j] - a[1][i][j]) - (a[3][i][j] - a[0][i][j])) /
                      (12 * FD_STEP_S);
}

static void
test_iframe_mdot_fd(void **state)
{
    sc_iframe f;
    static const double ts[] = {0.0, 250.0, -3000.0, 7190.0, 40000.0, 90000.0 /* outside */};
    double worst = 0.0;
    size_t k;
    (void)state;
    make_frame(&f, SC_IFRAME_ERFA, 0.1, 0.3 * SC_ARCSEC_RAD, 0.2 * SC_ARCSEC_RAD, -43200, 43200);
    for (k = 0; k < sizeof ts / sizeof ts[0]; k++) {
        double m[3][3], md[3][3], fd[3][3];
        int i, j;
        assert_int_equal(sc_iframe_to_itrs(&f, ts[k], m, md), SC_OK);
        m_fd(&f, ts[k], fd);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                /* 5e-15 /s: the budget above; the precession-nutation rate
                 * (dQ/dt ~ 3e-12 /s) left out would fail it 600 times over */
                tu_close(md[i][j], fd[i][j], 5e-15, "Mdot vs central difference (1/s)");
                if (fabs(md[i][j] - fd[i][j]) > worst)
                    worst = fabs(md[i][j] - fd[i][j]);
            }
    }
    print_message("Mdot vs 4th-order difference: max %.3e /s\n", worst);
}

static void
test_iframe_station(void **state)
{
    sc_iframe f;
    sc_station st;
    static const double ts[] = {0.0, 123.4, -555.5, 86400.0 /* outside */};
    static const double off[4] = {-2, -1, 1, 2};
    double r0[3], v0[3], worst = 0.0;
    size_t k;
    (void)state;
    make_frame(&f, SC_IFRAME_ERFA, 0.0, 0.0, 0.0, -3600, 3600);
    assert_int_equal(sc_station_init(&st, 40 * D2R, 116 * D2R, 50.0, 0, 0), SC_OK);
    /* at T0 the inertial frame is the Earth-fixed one */
    assert_int_equal(sc_iframe_station(&f, &st, 0.0, r0, v0), SC_OK);
    TU_CLOSE(dist3(r0, st.r_ecef_m), 0.0, 1e-8);
    /* |v| = omega * distance from the axis (CIP ~ z within 1e-6 rad here) */
    tu_close_rel(norm3(v0), SC_ERA_RATE_RAD_S * hypot(st.r_ecef_m[0], st.r_ecef_m[1]), 2e-6,
                 0.0, "|V| vs omega * rho");
    for (k = 0; k < sizeof ts / sizeof ts[0]; k++) {
        double r[3], v[3], p[4][3], vv[3];
        int i, n;
        assert_int_equal(sc_iframe_station(&f, &st, ts[k], r, v), SC_OK);
        for (n = 0; n < 4; n++)
            assert_int_equal(sc_iframe_station(&f, &st, ts[k] + off[n] * FD_STEP_S, p[n], vv),
                             SC_OK);
        /* as for Mdot, times |X_G0| = 6.37e6 m: truncation 1e-10 m/s,
         * rounding 1.2e-8 m/s outside the table */
        for (i = 0; i < 3; i++) {
            double fd = (8 * (p[2][i] - p[1][i]) - (p[3][i] - p[0][i])) / (12 * FD_STEP_S);
            tu_close(v[i], fd, 3e-8, "V_I vs central difference (m/s)");
            if (fabs(v[i] - fd) > worst)
                worst = fabs(v[i] - fd);
        }
        /* stays on the sphere of the station's geocentric distance */
        TU_CLOSE(norm3(r), norm3(st.r_ecef_m), 1e-8);
    }
    print_message("V_I vs 4th-order difference: max %.3e m/s\n", worst);
}

/* Expected (ERFA): the seed's shortcut puts a 40 N station 1.7 cm off after
 * 800 s, 15 cm after 100 min, 1.6 m after a day (measured with ERFA, at this
 * T0 and 116 E, with the shortcut turning at the ERA rate) */
static void
test_seed_shortcut(void **state)
{
    sc_iframe fe, fs, fw;
    sc_station st;
    static const double t[] = {800.0, 6000.0, 86400.0}, want[] = {0.017, 0.15, 1.6};
    int k;
    (void)state;
    make_frame(&fe, SC_IFRAME_ERFA, 0.0, 0.0, 0.0, -900, 900);
    make_frame(&fs, SC_IFRAME_SEED_ERA_RATE, 0.0, 0.0, 0.0, -900, 900);
    make_frame(&fw, SC_IFRAME_SEED_ROTATION, 0.0, 0.0, 0.0, -900, 900);
    assert_int_equal(sc_station_init(&st, 40 * D2R, 116 * D2R, 50.0, 0, 0), SC_OK);
    for (k = 0; k < 3; k++) {
        double re[3], ve[3], rs[3], vs[3], rw[3], vw[3], m[3][3], md[3][3], dw;
        double r_xy = hypot(st.r_ecef_m[0], st.r_ecef_m[1]);
        assert_int_equal(sc_iframe_station(&fe, &st, t[k], re, ve), SC_OK);
        assert_int_equal(sc_iframe_station(&fs, &st, t[k], rs, vs), SC_OK);
        assert_int_equal(sc_iframe_station(&fw, &st, t[k], rw, vw), SC_OK);
        print_message("shortcut vs ERFA after %6.0f s: ERA rate %.4f m (expected %.3f m), "
                      "WGS-84 omega %.4f m\n", t[k], dist3(re, rs), want[k], dist3(re, rw));
        tu_close_rel(dist3(re, rs), want[k], 0.15, 0.0, "seed shortcut offset (m)");
        /* the two shortcuts differ by a turn about z of (ERA rate - omega) t:
         * a chord of 2 rho sin(d/2), closed form; the angles (up to 6.3
         * rad) carry an ulp of 8.9e-16 rad each, 2 x 4.4e-9 m at rho */
        dw = (SC_ERA_RATE_RAD_S - SC_WGS84_OMEGA_RAD_S) * t[k];
        tu_close(dist3(rs, rw), 2 * r_xy * sin(fabs(dw) / 2), 1e-8, "WGS-84 vs ERA-rate chord (m)");
        /* the shortcut is R3(omega t) exactly */
        assert_int_equal(sc_iframe_to_itrs(&fw, t[k], m, md), SC_OK);
        TU_CLOSE(m[0][1], sin(SC_WGS84_OMEGA_RAD_S * t[k]), 1e-16);
        TU_CLOSE(md[0][0], -SC_WGS84_OMEGA_RAD_S * sin(SC_WGS84_OMEGA_RAD_S * t[k]), 1e-20);
        TU_CLOSE(m[2][2], 1.0, 0.0);
    }
}

static void
test_polar_motion(void **state)
{
    sc_iframe f0, fp;
    const double xp = 0.4 * SC_ARCSEC_RAD;
    double c0[3][3], cp[3][3], m0[3][3], mp[3][3], a0[3], ap[3], tilt;
    (void)state;
    make_frame(&f0, SC_IFRAME_ERFA, 0.0, 0.0, 0.0, -3600, 3600);
    make_frame(&fp, SC_IFRAME_ERFA, 0.0, xp, 0.0, -3600, 3600);
    sc_iframe_gcrs_matrix(&f0, c0);
    sc_iframe_gcrs_matrix(&fp, cp);
    /* W differs by a rotation of xp about the x axis' partner (y): C(T0)
     * turns by xp = 1.94e-6 rad (s' adds < 1e-12 rad) */
    tu_close(rot_angle(cp, c0), xp, 1e-12, "C(T0) change for xp = 0.4 as (rad)");
    /* the rotation axis of M(t) in the inertial frame tilts by xp too; the
     * precession-nutation part of M over 1 h (1e-8 rad) moves both axes
     * alike, leaving < 1e-10 rad in the difference */
    assert_int_equal(sc_iframe_to_itrs(&f0, 3600.0, m0, NULL), SC_OK);
    assert_int_equal(sc_iframe_to_itrs(&fp, 3600.0, mp, NULL), SC_OK);
    eraRm2v(m0, a0);
    eraRm2v(mp, ap);
    tilt = angle3(a0, ap);
    print_message("polar motion 0.4 as: axis tilt %.4e rad\n", tilt);
    tu_close(tilt, xp, 1e-10, "rotation axis tilt (rad)");
}

static void
test_iframe_invalid(void **state)
{
    sc_iframe f;
    sc_epoch t0 = {0, 0.0};
    double m[3][3];
    (void)state;
    assert_int_equal(sc_iframe_init(&f, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, 10, 20), SC_EINVAL);
    assert_int_equal(sc_iframe_init(&f, NULL, t0, NAN, 0, 0, SC_IFRAME_ERFA, -1, 1), SC_EINVAL);
    assert_int_equal(sc_iframe_init(&f, NULL, t0, 0, 0, 0, (sc_iframe_model)7, -1, 1), SC_EINVAL);
    assert_int_equal(sc_iframe_init(&f, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, -1, 1), SC_OK);
    assert_int_equal(sc_iframe_to_itrs(&f, NAN, m, NULL), SC_EINVAL);
    /* a long span is clipped to the node budget, and stays exact outside */
    assert_int_equal(sc_iframe_init(&f, NULL, t0, 0, 0, 0, SC_IFRAME_ERFA, -1e6, 1e6), SC_OK);
    assert_int_equal(f.n_nodes, SC_IFRAME_MAX_NODES);
    TU_CLOSE(f.t_begin_s, -48 * SC_IFRAME_NODE_STEP_S, 0.0);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_geodetic_roundtrip_grid),
        cmocka_unit_test(test_geodetic_csv),
        cmocka_unit_test(test_geodetic_invalid),
        cmocka_unit_test(test_station_axes),
        cmocka_unit_test(test_station_poles),
        cmocka_unit_test(test_cardinal_directions),
        cmocka_unit_test(test_azimuth_wrap),
        cmocka_unit_test(test_aer_csv),
        cmocka_unit_test(test_rae_roundtrip),
        cmocka_unit_test(test_rae_partials_fd),
        cmocka_unit_test(test_deflection),
        cmocka_unit_test(test_iframe_identity_at_t0),
        cmocka_unit_test(test_iframe_vs_erfa),
        cmocka_unit_test(test_iframe_mdot_fd),
        cmocka_unit_test(test_iframe_station),
        cmocka_unit_test(test_seed_shortcut),
        cmocka_unit_test(test_polar_motion),
        cmocka_unit_test(test_iframe_invalid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
