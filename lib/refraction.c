/*
 * refraction.c - refractivity (P.453), ray trace through an exponential
 * profile, P.834 bending, Saastamoinen delays, ionospheric delay.
 * See selfcal/refraction.h.
 */
#include <math.h>
#include <string.h>

#include "selfcal/constants.h"
#include "selfcal/refraction.h"
#include "selfcal/status.h"

/* 8-point Gauss-Legendre on [-1, 1] (Abramowitz & Stegun 25.4.30) */
static const double gl_x[4] = {0.1834346424956498, 0.5255324099163290,
                               0.7966664774136267, 0.9602898564975363};
static const double gl_w[4] = {0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};
/* panel edges in height above the station, m: dense where the integrands
 * change fastest (the bottom, where a low ray's 1/sqrt terms vary on a
 * scale of r0 sin^2(el) / 2, ~9 km at 3 deg) */
static const double panel_m[9] = {0.0, 1500.0, 4000.0, 8000.0, 15000.0,
                                  25000.0, 40000.0, 60000.0, SC_REFR_TOP_M};
#define TABLE_STEP_RAD (0.125 * SC_DEG_RAD)

void
sc_refr_atmos_standard(sc_refr_atmos *a)
{
    memset(a, 0, sizeof *a);
    a->pressure_hpa = 1013.25;
    a->temperature_k = 288.15;
    a->rh_percent = 60.0;
    a->scale_height_m = 7350.0;
    a->earth_radius_m = 6371000.0;
}

int
sc_refr_vapour(double p_hpa, double t_k, double rh_percent, double *e_hpa)
{
    double t, ef, es;
    if (!e_hpa || !(p_hpa > 0.0) || !(t_k >= 150.0 && t_k <= 350.0)
        || !(rh_percent >= 0.0 && rh_percent <= 100.0))
        return SC_EINVAL;
    t = t_k - 273.15;
    ef = 1.0 + 1e-4 * (7.2 + p_hpa * (0.0320 + 5.9e-6 * t * t));
    es = ef * 6.1121 * exp((18.678 - t / 234.5) * t / (t + 257.14));
    *e_hpa = 0.01 * rh_percent * es;
    return SC_OK;
}

int
sc_refr_refractivity(double p_hpa, double t_k, double rh_percent, double *n_units)
{
    double e;
    int st;
    if (!n_units)
        return SC_EINVAL;
    if ((st = sc_refr_vapour(p_hpa, t_k, rh_percent, &e)) < 0)
        return st;
    *n_units = 77.6 / t_k * (p_hpa + 4810.0 * e / t_k);
    return SC_OK;
}

int
sc_refr_model_init(const sc_refr_atmos *a, sc_refr_model *m)
{
    double n0;
    int st;
    if (!a || !m)
        return SC_EINVAL;
    if (!(a->scale_height_m >= 1000.0 && a->scale_height_m <= 20000.0)
        || !(a->earth_radius_m >= 1e6) || !(a->station_h_m >= -500.0 && a->station_h_m <= 9000.0))
        return SC_EINVAL;
    if ((st = sc_refr_refractivity(a->pressure_hpa, a->temperature_k, a->rh_percent, &n0)) < 0)
        return st;
    m->n0_units = n0;
    m->h_m = a->scale_height_m;
    m->r0_m = a->earth_radius_m + a->station_h_m;
    return SC_OK;
}

/* sqrt(r^2 - c^2) without the cancellation of r^2 - c^2 */
static double
leg(double r, double c)
{
    return sqrt((r - c) * (r + c));
}

/* the integrals of the differences from the vacuum ray, per unit of
 * N0 1e-6 H du (refraction.h note 1) */
typedef struct {
    double dphi, ds, excess, tau_direct;
} ray_sums;

static void
add_node(const sc_refr_model *m, double c, double h, double w, ray_sums *s)
{
    double nu = 1e-6 * m->n0_units * exp(-h / m->h_m), n = 1.0 + nu;
    double r = m->r0_m + h;
    double sa = leg(n * r, c), sb = leg(r, c);
    /* B - A = r^2 (1 - n^2) = -r^2 nu (2 + nu): the nu is in the weight */
    s->dphi -= w * c * r * (2.0 + nu) / (sa * sb * (sa + sb));
    s->ds -= w * r * c * c * (2.0 + nu) / (sa * sb * (n * sb + sa));
    s->excess += w * n * r / sa;
    s->tau_direct += w * c / (m->h_m * n * sa);
}

static void
integrate(const sc_refr_model *m, double c, ray_sums *s)
{
    double scale = 1e-6 * m->n0_units * m->h_m;
    int k, j;
    memset(s, 0, sizeof *s);
    for (k = 0; k < 8; k++) {
        double ua = -expm1(-panel_m[k] / m->h_m), ub = -expm1(-panel_m[k + 1] / m->h_m);
        double mid = 0.5 * (ua + ub), half = 0.5 * (ub - ua);
        for (j = 0; j < 8; j++) {
            double x = j < 4 ? -gl_x[j] : gl_x[j - 4], w = gl_w[j < 4 ? j : j - 4];
            double u = mid + half * x;
            add_node(m, c, -m->h_m * log1p(-u), scale * half * w, s);
        }
    }
}

int
sc_refr_trace(const sc_refr_model *m, double el_app_rad, sc_refr_ray *ray)
{
    double n0, c, rt, nt, phi, alpha, px, py, s_geo, lam;
    ray_sums s;
    if (!m || !ray || !(el_app_rad >= SC_REFR_MIN_EL_RAD && el_app_rad <= 0.5 * SC_PI))
        return SC_EINVAL;
    n0 = 1.0 + 1e-6 * m->n0_units;
    c = n0 * m->r0_m * cos(el_app_rad);
    rt = m->r0_m + SC_REFR_TOP_M;
    nt = 1.0 + 1e-6 * m->n0_units * exp(-SC_REFR_TOP_M / m->h_m);
    integrate(m, c, &s);
    /* vacuum ray of invariant c: phi_v = acos(c/rt) - acos(c/r0) */
    phi = atan2(leg(rt, c), c) - atan2(leg(m->r0_m, c), c) + s.dphi;
    alpha = atan2(leg(nt * rt, c), c) - phi;
    px = rt * sin(phi);
    py = rt * cos(phi) - m->r0_m;
    s_geo = leg(rt, c) - leg(m->r0_m, c) + s.ds;
    lam = px * cos(alpha) + py * sin(alpha);
    ray->tau_rad = el_app_rad - alpha;
    ray->tau_direct_rad = s.tau_direct;
    ray->p_m = -px * sin(alpha) + py * cos(alpha);
    ray->q_m = s_geo + s.excess - lam;
    ray->excess_m = s.excess;
    ray->phi_rad = phi;
    ray->path_m = s_geo;
    return SC_OK;
}

int
sc_refr_forward(const sc_refr_model *m, double el_rad, double range_m,
                double *el_app_rad, double *range_app_m)
{
    sc_refr_ray ray;
    double th;
    int it, st;
    if (!m || !el_app_rad || !range_app_m || !isfinite(el_rad) || !isfinite(range_m))
        return SC_EINVAL;
    if (el_rad < SC_REFR_MIN_EL_RAD || el_rad > 0.5 * SC_PI
        || range_m * sin(el_rad) < SC_REFR_TOP_M)
        return SC_EINVAL;
    /* first guess: the flat-Earth bending N cot(E) */
    th = el_rad + 1e-6 * m->n0_units / tan(el_rad);
    for (it = 0; it < 30; it++) {
        double next;
        if ((st = sc_refr_trace(m, th > 0.5 * SC_PI ? 0.5 * SC_PI : th, &ray)) < 0)
            return st;
        next = el_rad + ray.tau_rad - asin(ray.p_m / range_m);
        if (fabs(next - th) < 1e-13) {
            *el_app_rad = next;
            *range_app_m = ray.q_m + sqrt(range_m * range_m - ray.p_m * ray.p_m);
            return SC_OK;
        }
        th = next;
    }
    return SC_ENOCONV;
}

int
sc_refr_table_init(const sc_refr_atmos *a, sc_refr_table *t)
{
    sc_refr_model m;
    int k, n, st;
    if (!t)
        return SC_EINVAL;
    if ((st = sc_refr_model_init(a, &m)) < 0)
        return st;
    n = (int)ceil((0.5 * SC_PI - SC_REFR_MIN_EL_RAD) / TABLE_STEP_RAD) + 1;
    t->model = m;
    t->n = n;
    t->el0_rad = SC_REFR_MIN_EL_RAD;
    t->del_rad = TABLE_STEP_RAD;
    for (k = 0; k < n; k++) {
        sc_refr_ray ray;
        double e = t->el0_rad + k * t->del_rad;
        /* the last nodes pass the zenith: trace the mirror image (the
         * quantities are odd (tau, p) or even (q) about pi/2) */
        double em = e > 0.5 * SC_PI ? SC_PI - e : e;
        if ((st = sc_refr_trace(&m, em, &ray)) < 0)
            return st;
        t->tau[k] = em < e ? -ray.tau_rad : ray.tau_rad;
        t->p[k] = em < e ? -ray.p_m : ray.p_m;
        t->q[k] = ray.q_m;
    }
    return SC_OK;
}

/* four-point Lagrange interpolation of the three tables at el */
static void
table_eval(const sc_refr_table *t, double el, double *tau, double *p, double *q)
{
    double x = (el - t->el0_rad) / t->del_rad, w[4];
    int i = (int)floor(x) - 1, k;
    if (i < 0)
        i = 0;
    if (i > t->n - 4)
        i = t->n - 4;
    x -= i;
    w[0] = -(x - 1.0) * (x - 2.0) * (x - 3.0) / 6.0;
    w[1] = x * (x - 2.0) * (x - 3.0) / 2.0;
    w[2] = -x * (x - 1.0) * (x - 3.0) / 2.0;
    w[3] = x * (x - 1.0) * (x - 2.0) / 6.0;
    *tau = *p = *q = 0.0;
    for (k = 0; k < 4; k++) {
        *tau += w[k] * t->tau[i + k];
        *p += w[k] * t->p[i + k];
        *q += w[k] * t->q[i + k];
    }
}

int
sc_refr_correct_ray(const sc_refr_table *t, double el_app_rad, double range_app_m,
                    double *el_rad, double *range_m)
{
    double tau, p, q, lam;
    if (!t || !el_rad || !range_m || !isfinite(el_app_rad) || !isfinite(range_app_m))
        return SC_EINVAL;
    if (el_app_rad < t->el0_rad || el_app_rad > 0.5 * SC_PI)
        return SC_EDOMAIN;
    table_eval(t, el_app_rad, &tau, &p, &q);
    lam = range_app_m - q;
    if (lam * sin(el_app_rad) < SC_REFR_TOP_M)
        return SC_EDOMAIN;
    *el_rad = el_app_rad - tau + atan2(p, lam);
    *range_m = hypot(p, lam);
    return SC_OK;
}

int
sc_refr_p834_bending(double el_app_rad, double h_m, double *tau_rad)
{
    double e = el_app_rad / SC_DEG_RAD, h = h_m * 1e-3, d;
    if (!tau_rad || !(e >= 0.0) || !(h >= 0.0 && h <= 3.0))
        return SC_EINVAL;
    d = 1.314 + 0.6437 * e + 0.02869 * e * e + h * (0.2305 + 0.09428 * e + 0.01096 * e * e)
        + 0.008583 * h * h;
    *tau_rad = SC_DEG_RAD / d;
    return SC_OK;
}

int
sc_refr_saastamoinen(double p_hpa, double t_k, double e_hpa, double lat_rad,
                     double h_m, double *zhd_m, double *zwd_m)
{
    if (!zhd_m || !zwd_m || !(p_hpa > 0.0) || !(t_k > 0.0) || !(e_hpa >= 0.0)
        || !isfinite(lat_rad) || !isfinite(h_m))
        return SC_EINVAL;
    *zhd_m = 0.0022768 * p_hpa / (1.0 - 0.00266 * cos(2.0 * lat_rad) - 0.00028e-3 * h_m);
    *zwd_m = 0.002277 * (1255.0 / t_k + 0.05) * e_hpa;
    return SC_OK;
}

double
sc_refr_chao_dry(double el_rad)
{
    return 1.0 / (sin(el_rad) + 0.00143 / (tan(el_rad) + 0.0445));
}

double
sc_refr_chao_wet(double el_rad)
{
    return 1.0 / (sin(el_rad) + 0.00035 / (tan(el_rad) + 0.017));
}

int
sc_refr_iono_delay(double tec_tecu, double f_hz, double el_rad, double shell_h_m,
                   double r_earth_m, double *delay_m)
{
    double sz;
    if (!delay_m || !(tec_tecu >= 0.0) || !(f_hz > 0.0) || !(shell_h_m > 0.0)
        || !(r_earth_m > 0.0) || !isfinite(el_rad))
        return SC_EINVAL;
    sz = r_earth_m * cos(el_rad) / (r_earth_m + shell_h_m);
    *delay_m = 40.3 * tec_tecu * 1e16 / (f_hz * f_hz) / sqrt(1.0 - sz * sz);
    return SC_OK;
}
