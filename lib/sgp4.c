/*
 * sgp4.c - the SGP4/SDP4 propagator of two-line element sets, after the
 * revision of Vallado, Crawford, Hujsak and Kelso (2006, AIAA 2006-6753):
 * sgp4init, initl, dscom, dpper, dsinit, dspace, sgp4, gstime and
 * getgravconst of its reference code.  See selfcal/sgp4.h.
 *
 * The formulas, the order of their operations and the reference code's
 * branches are kept (Lyddane's modification below 0.2 rad of perturbed
 * inclination, the 'a'/'i' operation modes, the simplified drag below
 * 220 km of perigee, the 720 min steps of the resonance integrator, the
 * error codes), so that the results agree with the reference to rounding.
 * Units are the theory's: Earth radii, minutes, radians; the state comes
 * out in km and km/s.
 *
 * Angle reductions follow python-sgp4's transcription (the specification
 * used here, which this code reproduces bit for bit on the verification
 * set): where it reduces with the floored modulo (result in [0, 2 pi)) it
 * is fmod_floor here, where it emulates C's fmod it is fmod.  The C++
 * original takes fmod everywhere; the two part by a 2 pi in angles that
 * only enter sines, cosines or differences, 4e-8 km at most on the set.
 *
 * Not kept: the reference caches the resonance integrator's state in the
 * element set between calls; here every propagation integrates from the
 * epoch, which is where the reference restarts whenever the cached state
 * cannot be continued, and which yields the same numbers (the steps are
 * the same whatever the order of the calls).  Added: elements with an
 * eccentricity outside [0, 1) or a mean motion <= 0, for which the
 * reference computes NaN (or stops in sqrt), are refused at
 * initialisation with the code of its own eccentricity or mean-motion
 * check.
 */
#include <math.h>
#include <string.h>

#include "selfcal/sgp4.h"
#include "selfcal/status.h"

#define SGP4_PI 3.14159265358979323846
#define TWOPI (2.0 * SGP4_PI)
#define X2O3 (2.0 / 3.0)
#define DEG_RAD (SGP4_PI / 180.0)

/* the divisor that replaces 1 + cos i near i = 180 deg */
#define TEMP4 1.5e-12

/* the Julian date of 1949 Dec 31 0h, the origin of the reference's epoch
 * (days) */
#define JD_1950 2433281.5

/* Earth's rotation rate of the reference's resonance terms (rad/min:
 * 7.29211514668855e-5 rad/s) */
#define RPTIM_RAD_MIN 4.37526908801129966e-3

/* Earth's rotation rate against the mean equinox for the TEME -> PEF
 * velocity (rad/s) */
#define OMEGA_EARTH_RAD_S 7.29211514670698e-5

/* the Sun's and the Moon's mean motions (rad/min) and eccentricities */
#define ZNS_RAD_MIN 1.19459e-5
#define ZES 0.01675
#define ZNL_RAD_MIN 1.5835218e-4
#define ZEL 0.05490

/* resonance integrator: step (min) and half its square (min^2) */
#define STEPP_MIN 720.0
#define STEPN_MIN (-720.0)
#define STEP2_MIN2 259200.0

/* Python's x % y for floats (the sign of y; y > 0 here): what the
 * reference reduces angles with where it does not emulate fmod */
static double
fmod_floor(double x, double y)
{
    double m = fmod(x, y);
    if (m != 0.0) {
        if ((y < 0.0) != (m < 0.0))
            m += y;
    } else {
        m = copysign(0.0, y);
    }
    return m;
}

/* ------------------------------------------------------------------------ */
/* getgravconst */

static int
gravconst(int which, sc_sgp4 *s)
{
    switch (which) {
    case SC_SGP4_WGS72OLD:
        s->mu = 398600.79964; /* km^3/s^2 */
        s->radiusearthkm = 6378.135;
        s->xke = 0.0743669161; /* 1/min, Earth radii^1.5 */
        s->j2 = 0.001082616;
        s->j3 = -0.00000253881;
        s->j4 = -0.00000165597;
        break;
    case SC_SGP4_WGS72:
        s->mu = 398600.8;
        s->radiusearthkm = 6378.135;
        s->xke = 60.0 / sqrt(s->radiusearthkm * s->radiusearthkm * s->radiusearthkm / s->mu);
        s->j2 = 0.001082616;
        s->j3 = -0.00000253881;
        s->j4 = -0.00000165597;
        break;
    case SC_SGP4_WGS84:
        s->mu = 398600.5;
        s->radiusearthkm = 6378.137;
        s->xke = 60.0 / sqrt(s->radiusearthkm * s->radiusearthkm * s->radiusearthkm / s->mu);
        s->j2 = 0.00108262998905;
        s->j3 = -0.00000253215306;
        s->j4 = -0.00000161098761;
        break;
    default:
        return SC_EINVAL;
    }
    s->tumin = 1.0 / s->xke; /* min */
    s->j3oj2 = s->j3 / s->j2;
    return SC_OK;
}

/* ------------------------------------------------------------------------ */
/* gstime */

double
sc_sgp4_gstime(double jdut1)
{
    double tut1 = (jdut1 - 2451545.0) / 36525.0;
    double temp = -6.2e-6 * tut1 * tut1 * tut1 + 0.093104 * tut1 * tut1 +
                  (876600.0 * 3600 + 8640184.812866) * tut1 + 67310.54841; /* s */
    temp = fmod_floor(temp * DEG_RAD / 240.0, TWOPI); /* 360 deg / 86400 s */
    if (temp < 0.0)
        temp += TWOPI;
    return temp;
}

/* ------------------------------------------------------------------------ */
/* dpper: the lunar-solar long-period periodics of deep-space orbits at t
 * (min), applied to the elements */

static void
dpper(const sc_sgp4 *s, double t, double *ep, double *inclp, double *nodep, double *argpp,
      double *mp)
{
    double zm, zf, sinzf, f2, f3, ses, sis, sls, sghs, shs, sel, sil, sll, sghl, shll;
    double pe, pinc, pl, pgh, ph, sinip, cosip;

    zm = s->zmos + ZNS_RAD_MIN * t;
    zf = zm + 2.0 * ZES * sin(zm);
    sinzf = sin(zf);
    f2 = 0.5 * sinzf * sinzf - 0.25;
    f3 = -0.5 * sinzf * cos(zf);
    ses = s->se2 * f2 + s->se3 * f3;
    sis = s->si2 * f2 + s->si3 * f3;
    sls = s->sl2 * f2 + s->sl3 * f3 + s->sl4 * sinzf;
    sghs = s->sgh2 * f2 + s->sgh3 * f3 + s->sgh4 * sinzf;
    shs = s->sh2 * f2 + s->sh3 * f3;
    zm = s->zmol + ZNL_RAD_MIN * t;
    zf = zm + 2.0 * ZEL * sin(zm);
    sinzf = sin(zf);
    f2 = 0.5 * sinzf * sinzf - 0.25;
    f3 = -0.5 * sinzf * cos(zf);
    sel = s->ee2 * f2 + s->e3 * f3;
    sil = s->xi2 * f2 + s->xi3 * f3;
    sll = s->xl2 * f2 + s->xl3 * f3 + s->xl4 * sinzf;
    sghl = s->xgh2 * f2 + s->xgh3 * f3 + s->xgh4 * sinzf;
    shll = s->xh2 * f2 + s->xh3 * f3;
    pe = ses + sel;
    pinc = sis + sil;
    pl = sls + sll;
    pgh = sghs + sghl;
    ph = shs + shll;

    pe = pe - s->peo;
    pinc = pinc - s->pinco;
    pl = pl - s->plo;
    pgh = pgh - s->pgho;
    ph = ph - s->pho;
    *inclp = *inclp + pinc;
    *ep = *ep + pe;
    sinip = sin(*inclp);
    cosip = cos(*inclp);

    /* the reference's Lyddane choice: on the perturbed inclination */
    if (*inclp >= 0.2) {
        ph /= sinip;
        pgh -= cosip * ph;
        *argpp += pgh;
        *nodep += ph;
        *mp += pl;
    } else {
        double sinop = sin(*nodep), cosop = cos(*nodep);
        double alfdp = sinip * sinop, betdp = sinip * cosop;
        double dalf = ph * cosop + pinc * cosip * sinop;
        double dbet = -ph * sinop + pinc * cosip * cosop;
        double xls, xnoh;
        alfdp = alfdp + dalf;
        betdp = betdp + dbet;
        *nodep = fmod(*nodep, TWOPI);
        /* AFSPC's code takes the node into [0, 2 pi) here */
        if (*nodep < 0.0 && s->opsmode == SC_SGP4_AFSPC)
            *nodep = *nodep + TWOPI;
        xls = *mp + *argpp + pl + pgh + (cosip - pinc * sinip) * *nodep;
        xnoh = *nodep;
        *nodep = atan2(alfdp, betdp);
        if (*nodep < 0.0 && s->opsmode == SC_SGP4_AFSPC)
            *nodep = *nodep + TWOPI;
        if (fabs(xnoh - *nodep) > SGP4_PI) {
            if (*nodep < xnoh)
                *nodep = *nodep + TWOPI;
            else
                *nodep = *nodep - TWOPI;
        }
        *mp += pl;
        *argpp = xls - *mp - cosip * *nodep;
    }
}

/* ------------------------------------------------------------------------ */
/* dscom: the lunar-solar terms common to the secular and periodic parts */

typedef struct {
    double sinim, cosim, emsq;
    double s1, s2, s3, s4, s5, ss1, ss2, ss3, ss4, ss5;
    double sz1, sz3, sz11, sz13, sz21, sz23, sz31, sz33;
    double z1, z3, z11, z13, z21, z23, z31, z33;
} dscom_out;

/* epoch (days from 1950), tc (min), elements; fills the periodics'
 * coefficients of s and what dsinit needs */
static void
dscom(double epoch, double ep, double argpp, double tc, double inclp, double nodep, double np,
      sc_sgp4 *s, dscom_out *o)
{
    const double c1ss = 2.9864797e-6, c1l = 4.7968065e-7;
    const double zsinis = 0.39785416, zcosis = 0.91744867;
    const double zcosgs = 0.1945905, zsings = -0.98088458;
    double nm = np, em = ep;
    double snodm = sin(nodep), cnodm = cos(nodep);
    double sinomm = sin(argpp), cosomm = cos(argpp);
    double sinim = sin(inclp), cosim = cos(inclp);
    double emsq = em * em, betasq = 1.0 - emsq, rtemsq = sqrt(betasq);
    double day, xnodce, stem, ctem, zcosil, zsinil, zsinhl, zcoshl, gam, zx, zy;
    double zcosgl, zsingl, zcosg, zsing, zcosi, zsini, zcosh, zsinh, cc, xnoi;
    double s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0;
    double ss1 = 0, ss2 = 0, ss3 = 0, ss4 = 0, ss5 = 0, ss6 = 0, ss7 = 0;
    double z1 = 0, z2 = 0, z3 = 0, z11 = 0, z12 = 0, z13 = 0, z21 = 0, z22 = 0, z23 = 0;
    double z31 = 0, z32 = 0, z33 = 0;
    double sz1 = 0, sz2 = 0, sz3 = 0, sz11 = 0, sz12 = 0, sz13 = 0, sz21 = 0, sz22 = 0,
           sz23 = 0, sz31 = 0, sz32 = 0, sz33 = 0;
    int lsflg;

    s->peo = 0.0;
    s->pinco = 0.0;
    s->plo = 0.0;
    s->pgho = 0.0;
    s->pho = 0.0;
    day = epoch + 18261.5 + tc / 1440.0; /* days from 1900 Jan 0.5 */
    xnodce = fmod_floor(4.5236020 - 9.2422029e-4 * day, TWOPI);
    stem = sin(xnodce);
    ctem = cos(xnodce);
    zcosil = 0.91375164 - 0.03568096 * ctem;
    zsinil = sqrt(1.0 - zcosil * zcosil);
    zsinhl = 0.089683511 * stem / zsinil;
    zcoshl = sqrt(1.0 - zsinhl * zsinhl);
    gam = 5.8351514 + 0.0019443680 * day;
    zx = 0.39785416 * stem / zsinil;
    zy = zcoshl * ctem + 0.91744867 * zsinhl * stem;
    zx = atan2(zx, zy);
    zx = gam + zx - xnodce;
    zcosgl = cos(zx);
    zsingl = sin(zx);

    /* first pass the Sun, second the Moon */
    zcosg = zcosgs;
    zsing = zsings;
    zcosi = zcosis;
    zsini = zsinis;
    zcosh = cnodm;
    zsinh = snodm;
    cc = c1ss;
    xnoi = 1.0 / nm;

    for (lsflg = 1; lsflg <= 2; lsflg++) {
        double a1 = zcosg * zcosh + zsing * zcosi * zsinh;
        double a3 = -zsing * zcosh + zcosg * zcosi * zsinh;
        double a7 = -zcosg * zsinh + zsing * zcosi * zcosh;
        double a8 = zsing * zsini;
        double a9 = zsing * zsinh + zcosg * zcosi * zcosh;
        double a10 = zcosg * zsini;
        double a2 = cosim * a7 + sinim * a8;
        double a4 = cosim * a9 + sinim * a10;
        double a5 = -sinim * a7 + cosim * a8;
        double a6 = -sinim * a9 + cosim * a10;
        double x1 = a1 * cosomm + a2 * sinomm;
        double x2 = a3 * cosomm + a4 * sinomm;
        double x3 = -a1 * sinomm + a2 * cosomm;
        double x4 = -a3 * sinomm + a4 * cosomm;
        double x5 = a5 * sinomm;
        double x6 = a6 * sinomm;
        double x7 = a5 * cosomm;
        double x8 = a6 * cosomm;

        z31 = 12.0 * x1 * x1 - 3.0 * x3 * x3;
        z32 = 24.0 * x1 * x2 - 6.0 * x3 * x4;
        z33 = 12.0 * x2 * x2 - 3.0 * x4 * x4;
        z1 = 3.0 * (a1 * a1 + a2 * a2) + z31 * emsq;
        z2 = 6.0 * (a1 * a3 + a2 * a4) + z32 * emsq;
        z3 = 3.0 * (a3 * a3 + a4 * a4) + z33 * emsq;
        z11 = -6.0 * a1 * a5 + emsq * (-24.0 * x1 * x7 - 6.0 * x3 * x5);
        z12 = -6.0 * (a1 * a6 + a3 * a5) +
              emsq * (-24.0 * (x2 * x7 + x1 * x8) - 6.0 * (x3 * x6 + x4 * x5));
        z13 = -6.0 * a3 * a6 + emsq * (-24.0 * x2 * x8 - 6.0 * x4 * x6);
        z21 = 6.0 * a2 * a5 + emsq * (24.0 * x1 * x5 - 6.0 * x3 * x7);
        z22 = 6.0 * (a4 * a5 + a2 * a6) +
              emsq * (24.0 * (x2 * x5 + x1 * x6) - 6.0 * (x4 * x7 + x3 * x8));
        z23 = 6.0 * a4 * a6 + emsq * (24.0 * x2 * x6 - 6.0 * x4 * x8);
        z1 = z1 + z1 + betasq * z31;
        z2 = z2 + z2 + betasq * z32;
        z3 = z3 + z3 + betasq * z33;
        s3 = cc * xnoi;
        s2 = -0.5 * s3 / rtemsq;
        s4 = s3 * rtemsq;
        s1 = -15.0 * em * s4;
        s5 = x1 * x3 + x2 * x4;
        s6 = x2 * x3 + x1 * x4;
        s7 = x2 * x4 - x1 * x3;

        if (lsflg == 1) {
            ss1 = s1;
            ss2 = s2;
            ss3 = s3;
            ss4 = s4;
            ss5 = s5;
            ss6 = s6;
            ss7 = s7;
            sz1 = z1;
            sz2 = z2;
            sz3 = z3;
            sz11 = z11;
            sz12 = z12;
            sz13 = z13;
            sz21 = z21;
            sz22 = z22;
            sz23 = z23;
            sz31 = z31;
            sz32 = z32;
            sz33 = z33;
            zcosg = zcosgl;
            zsing = zsingl;
            zcosi = zcosil;
            zsini = zsinil;
            zcosh = zcoshl * cnodm + zsinhl * snodm;
            zsinh = snodm * zcoshl - cnodm * zsinhl;
            cc = c1l;
        }
    }

    s->zmol = fmod_floor(4.7199672 + 0.22997150 * day - gam, TWOPI);
    s->zmos = fmod_floor(6.2565837 + 0.017201977 * day, TWOPI);

    /* the Sun's */
    s->se2 = 2.0 * ss1 * ss6;
    s->se3 = 2.0 * ss1 * ss7;
    s->si2 = 2.0 * ss2 * sz12;
    s->si3 = 2.0 * ss2 * (sz13 - sz11);
    s->sl2 = -2.0 * ss3 * sz2;
    s->sl3 = -2.0 * ss3 * (sz3 - sz1);
    s->sl4 = -2.0 * ss3 * (-21.0 - 9.0 * emsq) * ZES;
    s->sgh2 = 2.0 * ss4 * sz32;
    s->sgh3 = 2.0 * ss4 * (sz33 - sz31);
    s->sgh4 = -18.0 * ss4 * ZES;
    s->sh2 = -2.0 * ss2 * sz22;
    s->sh3 = -2.0 * ss2 * (sz23 - sz21);

    /* the Moon's */
    s->ee2 = 2.0 * s1 * s6;
    s->e3 = 2.0 * s1 * s7;
    s->xi2 = 2.0 * s2 * z12;
    s->xi3 = 2.0 * s2 * (z13 - z11);
    s->xl2 = -2.0 * s3 * z2;
    s->xl3 = -2.0 * s3 * (z3 - z1);
    s->xl4 = -2.0 * s3 * (-21.0 - 9.0 * emsq) * ZEL;
    s->xgh2 = 2.0 * s4 * z32;
    s->xgh3 = 2.0 * s4 * (z33 - z31);
    s->xgh4 = -18.0 * s4 * ZEL;
    s->xh2 = -2.0 * s2 * z22;
    s->xh3 = -2.0 * s2 * (z23 - z21);

    o->sinim = sinim;
    o->cosim = cosim;
    o->emsq = emsq;
    o->s1 = s1;
    o->s2 = s2;
    o->s3 = s3;
    o->s4 = s4;
    o->s5 = s5;
    o->ss1 = ss1;
    o->ss2 = ss2;
    o->ss3 = ss3;
    o->ss4 = ss4;
    o->ss5 = ss5;
    o->sz1 = sz1;
    o->sz3 = sz3;
    o->sz11 = sz11;
    o->sz13 = sz13;
    o->sz21 = sz21;
    o->sz23 = sz23;
    o->sz31 = sz31;
    o->sz33 = sz33;
    o->z1 = z1;
    o->z3 = z3;
    o->z11 = z11;
    o->z13 = z13;
    o->z21 = z21;
    o->z23 = z23;
    o->z31 = z31;
    o->z33 = z33;
}

/* ------------------------------------------------------------------------ */
/* dsinit: the secular lunar-solar rates and the resonance terms of half-day
 * and one-day orbits, at the epoch (the reference's t = tc = 0) */

static void
dsinit(const dscom_out *o, double eccsq, double xpidot, sc_sgp4 *s)
{
    const double q22 = 1.7891679e-6, q31 = 2.1460748e-6, q33 = 2.2123015e-7;
    const double root22 = 1.7891679e-6, root44 = 7.3636953e-9, root54 = 2.1765803e-9;
    const double root32 = 3.7393792e-7, root52 = 1.1428639e-7;
    const double tc = 0.0;
    double cosim = o->cosim, sinim = o->sinim, emsq = o->emsq;
    double nm = s->no_unkozai, em = s->ecco, inclm = s->inclo;
    double ses, sis, sls, sghs, shs, sgs, sghl, shll, theta;

    s->irez = 0;
    if (0.0034906585 < nm && nm < 0.0052359877)
        s->irez = 1;
    if (8.26e-3 <= nm && nm <= 9.24e-3 && em >= 0.5)
        s->irez = 2;

    /* the Sun's */
    ses = o->ss1 * ZNS_RAD_MIN * o->ss5;
    sis = o->ss2 * ZNS_RAD_MIN * (o->sz11 + o->sz13);
    sls = -ZNS_RAD_MIN * o->ss3 * (o->sz1 + o->sz3 - 14.0 - 6.0 * emsq);
    sghs = o->ss4 * ZNS_RAD_MIN * (o->sz31 + o->sz33 - 6.0);
    shs = -ZNS_RAD_MIN * o->ss2 * (o->sz21 + o->sz23);
    /* inclination within 3 deg of 0 or 180: no node rate */
    if (inclm < 5.2359877e-2 || inclm > SGP4_PI - 5.2359877e-2)
        shs = 0.0;
    if (sinim != 0.0)
        shs = shs / sinim;
    sgs = sghs - cosim * shs;

    /* the Moon's */
    s->dedt = ses + o->s1 * ZNL_RAD_MIN * o->s5;
    s->didt = sis + o->s2 * ZNL_RAD_MIN * (o->z11 + o->z13);
    s->dmdt = sls - ZNL_RAD_MIN * o->s3 * (o->z1 + o->z3 - 14.0 - 6.0 * emsq);
    sghl = o->s4 * ZNL_RAD_MIN * (o->z31 + o->z33 - 6.0);
    shll = -ZNL_RAD_MIN * o->s2 * (o->z21 + o->z23);
    if (inclm < 5.2359877e-2 || inclm > SGP4_PI - 5.2359877e-2)
        shll = 0.0;
    s->domdt = sgs + sghl;
    s->dnodt = shs;
    if (sinim != 0.0) {
        s->domdt = s->domdt - cosim / sinim * shll;
        s->dnodt = s->dnodt + shll / sinim;
    }

    theta = fmod_floor(s->gsto + tc * RPTIM_RAD_MIN, TWOPI);

    if (s->irez != 0) {
        double aonv = pow(nm / s->xke, X2O3);
        if (s->irez == 2) {
            /* half-day resonance, on the epoch's eccentricity */
            double cosisq = cosim * cosim, eoc, sini2;
            double g201, g211, g310, g322, g410, g422, g520, g521, g532, g533;
            double f220, f221, f321, f322, f441, f442, f522, f523, f542, f543;
            double xno2, ainv2, temp1, temp;
            em = s->ecco;
            emsq = eccsq;
            eoc = em * emsq;
            g201 = -0.306 - (em - 0.64) * 0.440;
            if (em <= 0.65) {
                g211 = 3.616 - 13.2470 * em + 16.2900 * emsq;
                g310 = -19.302 + 117.3900 * em - 228.4190 * emsq + 156.5910 * eoc;
                g322 = -18.9068 + 109.7927 * em - 214.6334 * emsq + 146.5816 * eoc;
                g410 = -41.122 + 242.6940 * em - 471.0940 * emsq + 313.9530 * eoc;
                g422 = -146.407 + 841.8800 * em - 1629.014 * emsq + 1083.4350 * eoc;
                g520 = -532.114 + 3017.977 * em - 5740.032 * emsq + 3708.2760 * eoc;
            } else {
                g211 = -72.099 + 331.819 * em - 508.738 * emsq + 266.724 * eoc;
                g310 = -346.844 + 1582.851 * em - 2415.925 * emsq + 1246.113 * eoc;
                g322 = -342.585 + 1554.908 * em - 2366.899 * emsq + 1215.972 * eoc;
                g410 = -1052.797 + 4758.686 * em - 7193.992 * emsq + 3651.957 * eoc;
                g422 = -3581.690 + 16178.110 * em - 24462.770 * emsq + 12422.520 * eoc;
                if (em > 0.715)
                    g520 = -5149.66 + 29936.92 * em - 54087.36 * emsq + 31324.56 * eoc;
                else
                    g520 = 1464.74 - 4664.75 * em + 3763.64 * emsq;
            }
            if (em < 0.7) {
                g533 = -919.22770 + 4988.6100 * em - 9064.7700 * emsq + 5542.21 * eoc;
                g521 = -822.71072 + 4568.6173 * em - 8491.4146 * emsq + 5337.524 * eoc;
                g532 = -853.66600 + 4690.2500 * em - 8624.7700 * emsq + 5341.4 * eoc;
            } else {
                g533 = -37995.780 + 161616.52 * em - 229838.20 * emsq + 109377.94 * eoc;
                g521 = -51752.104 + 218913.95 * em - 309468.16 * emsq + 146349.42 * eoc;
                g532 = -40023.880 + 170470.89 * em - 242699.48 * emsq + 115605.82 * eoc;
            }
            sini2 = sinim * sinim;
            f220 = 0.75 * (1.0 + 2.0 * cosim + cosisq);
            f221 = 1.5 * sini2;
            f321 = 1.875 * sinim * (1.0 - 2.0 * cosim - 3.0 * cosisq);
            f322 = -1.875 * sinim * (1.0 + 2.0 * cosim - 3.0 * cosisq);
            f441 = 35.0 * sini2 * f220;
            f442 = 39.3750 * sini2 * sini2;
            f522 = 9.84375 * sinim *
                   (sini2 * (1.0 - 2.0 * cosim - 5.0 * cosisq) +
                    0.33333333 * (-2.0 + 4.0 * cosim + 6.0 * cosisq));
            f523 = sinim * (4.92187512 * sini2 * (-2.0 - 4.0 * cosim + 10.0 * cosisq) +
                            6.56250012 * (1.0 + 2.0 * cosim - 3.0 * cosisq));
            f542 = 29.53125 * sinim *
                   (2.0 - 8.0 * cosim + cosisq * (-12.0 + 8.0 * cosim + 10.0 * cosisq));
            f543 = 29.53125 * sinim *
                   (-2.0 - 8.0 * cosim + cosisq * (12.0 + 8.0 * cosim - 10.0 * cosisq));
            xno2 = nm * nm;
            ainv2 = aonv * aonv;
            temp1 = 3.0 * xno2 * ainv2;
            temp = temp1 * root22;
            s->d2201 = temp * f220 * g201;
            s->d2211 = temp * f221 * g211;
            temp1 = temp1 * aonv;
            temp = temp1 * root32;
            s->d3210 = temp * f321 * g310;
            s->d3222 = temp * f322 * g322;
            temp1 = temp1 * aonv;
            temp = 2.0 * temp1 * root44;
            s->d4410 = temp * f441 * g410;
            s->d4422 = temp * f442 * g422;
            temp1 = temp1 * aonv;
            temp = temp1 * root52;
            s->d5220 = temp * f522 * g520;
            s->d5232 = temp * f523 * g532;
            temp = 2.0 * temp1 * root54;
            s->d5421 = temp * f542 * g521;
            s->d5433 = temp * f543 * g533;
            s->xlamo = fmod_floor(s->mo + s->nodeo + s->nodeo - theta - theta, TWOPI);
            s->xfact = s->mdot + s->dmdt + 2.0 * (s->nodedot + s->dnodt - RPTIM_RAD_MIN) -
                       s->no_unkozai;
        }
        if (s->irez == 1) {
            /* one-day (synchronous) resonance */
            double g200 = 1.0 + emsq * (-2.5 + 0.8125 * emsq);
            double g310 = 1.0 + 2.0 * emsq;
            double g300 = 1.0 + emsq * (-6.0 + 6.60937 * emsq);
            double f220 = 0.75 * (1.0 + cosim) * (1.0 + cosim);
            double f311 = 0.9375 * sinim * sinim * (1.0 + 3.0 * cosim) - 0.75 * (1.0 + cosim);
            double f330 = 1.0 + cosim;
            f330 = 1.875 * f330 * f330 * f330;
            s->del1 = 3.0 * nm * nm * aonv * aonv;
            s->del2 = 2.0 * s->del1 * f220 * g200 * q22;
            s->del3 = 3.0 * s->del1 * f330 * g300 * q33 * aonv;
            s->del1 = s->del1 * f311 * g310 * q31 * aonv;
            s->xlamo = fmod_floor(s->mo + s->nodeo + s->argpo - theta, TWOPI);
            s->xfact = s->mdot + xpidot - RPTIM_RAD_MIN + s->dmdt + s->domdt + s->dnodt -
                       s->no_unkozai;
        }
        /* the integrator's start */
        s->xli0 = s->xlamo;
        s->xni0 = s->no_unkozai;
        s->atime0 = 0.0;
    }
}

/* ------------------------------------------------------------------------ */
/* dspace: the secular lunar-solar terms and the resonance integrator at t
 * (min); em, argpm, inclm, nodem, mm, nm are updated in place */

static void
dspace(const sc_sgp4 *s, double t, double *em, double *argpm, double *inclm, double *mm,
       double *nodem, double *nm)
{
    const double fasx2 = 0.13130908, fasx4 = 2.8843198, fasx6 = 0.37448087;
    const double g22 = 5.7686396, g32 = 0.95240898, g44 = 1.8014998, g52 = 1.0508330,
                 g54 = 4.4108898;
    double tc = t, theta;
    double atime = s->atime0, xli = s->xli0, xni = s->xni0;

    theta = fmod_floor(s->gsto + tc * RPTIM_RAD_MIN, TWOPI);
    *em = *em + s->dedt * t;
    *inclm = *inclm + s->didt * t;
    *argpm = *argpm + s->domdt * t;
    *nodem = *nodem + s->dnodt * t;
    *mm = *mm + s->dmdt * t;

    if (s->irez != 0) {
        /* Euler-Maclaurin steps of 720 min from the epoch towards t, then
         * a Taylor step of the rest */
        double delt = t > 0.0 ? STEPP_MIN : STEPN_MIN;
        double xndt = 0.0, xldot = 0.0, xnddt = 0.0, xl, ft, dndt;
        for (;;) {
            if (s->irez != 2) {
                xndt = s->del1 * sin(xli - fasx2) + s->del2 * sin(2.0 * (xli - fasx4)) +
                       s->del3 * sin(3.0 * (xli - fasx6));
                xldot = xni + s->xfact;
                xnddt = s->del1 * cos(xli - fasx2) + 2.0 * s->del2 * cos(2.0 * (xli - fasx4)) +
                        3.0 * s->del3 * cos(3.0 * (xli - fasx6));
                xnddt = xnddt * xldot;
            } else {
                double xomi = s->argpo + s->argpdot * atime;
                double x2omi = xomi + xomi, x2li = xli + xli;
                xndt = (s->d2201 * sin(x2omi + xli - g22) + s->d2211 * sin(xli - g22) +
                        s->d3210 * sin(xomi + xli - g32) + s->d3222 * sin(-xomi + xli - g32) +
                        s->d4410 * sin(x2omi + x2li - g44) + s->d4422 * sin(x2li - g44) +
                        s->d5220 * sin(xomi + xli - g52) + s->d5232 * sin(-xomi + xli - g52) +
                        s->d5421 * sin(xomi + x2li - g54) + s->d5433 * sin(-xomi + x2li - g54));
                xldot = xni + s->xfact;
                xnddt = (s->d2201 * cos(x2omi + xli - g22) + s->d2211 * cos(xli - g22) +
                         s->d3210 * cos(xomi + xli - g32) + s->d3222 * cos(-xomi + xli - g32) +
                         s->d5220 * cos(xomi + xli - g52) + s->d5232 * cos(-xomi + xli - g52) +
                         2.0 * (s->d4410 * cos(x2omi + x2li - g44) + s->d4422 * cos(x2li - g44) +
                                s->d5421 * cos(xomi + x2li - g54) +
                                s->d5433 * cos(-xomi + x2li - g54)));
                xnddt = xnddt * xldot;
            }
            if (fabs(t - atime) < STEPP_MIN) {
                ft = t - atime;
                break;
            }
            xli = xli + xldot * delt + xndt * STEP2_MIN2;
            xni = xni + xndt * delt + xnddt * STEP2_MIN2;
            atime = atime + delt;
        }
        *nm = xni + xndt * ft + xnddt * ft * ft * 0.5;
        xl = xli + xldot * ft + xndt * ft * ft * 0.5;
        if (s->irez != 1) {
            *mm = xl - 2.0 * *nodem + 2.0 * theta;
            dndt = *nm - s->no_unkozai;
        } else {
            *mm = xl - *nodem - *argpm + theta;
            dndt = *nm - s->no_unkozai;
        }
        *nm = s->no_unkozai + dndt;
    }
}

/* ------------------------------------------------------------------------ */
/* sgp4: the state at t (min); returns the reference's error code, r and v
 * written when it is 0 or SC_SGP4_EDECAYED */

static int
sgp4_at(const sc_sgp4 *s, double t, double r[3], double v[3])
{
    double vkmpersec = s->radiusearthkm * s->xke / 60.0;
    double xmdf, argpdf, nodedf, argpm, mm, t2, nodem, tempa, tempe, templ;
    double nm, em, inclm, am, xlm, temp;
    double ep, xincp, argpp, nodep, mp, sinip, cosip, aycof, xlcof, con41, x1mth2, x7thm1;
    double axnl, aynl, xl, u, eo1, tem5, sineo1 = 0.0, coseo1 = 0.0;
    double ecose, esine, el2, pl, rl, rdotl, rvdotl, betal, sinu, cosu, su, sin2u, cos2u;
    double temp1, temp2, mrt, xnode, xinc, mvt, rvdot;
    double sinsu, cossu, snod, cnod, sini, cosi, xmx, xmy, ux, uy, uz, vx, vy, vz, mr;
    int ktr;

    /* secular gravity and drag */
    xmdf = s->mo + s->mdot * t;
    argpdf = s->argpo + s->argpdot * t;
    nodedf = s->nodeo + s->nodedot * t;
    argpm = argpdf;
    mm = xmdf;
    t2 = t * t;
    nodem = nodedf + s->nodecf * t2;
    tempa = 1.0 - s->cc1 * t;
    tempe = s->bstar * s->cc4 * t;
    templ = s->t2cof * t2;

    if (s->isimp != 1) {
        double delomg = s->omgcof * t;
        double delmtemp = 1.0 + s->eta * cos(xmdf);
        double delm = s->xmcof * (delmtemp * delmtemp * delmtemp - s->delmo);
        double t3, t4;
        temp = delomg + delm;
        mm = xmdf + temp;
        argpm = argpdf - temp;
        t3 = t2 * t;
        t4 = t3 * t;
        tempa = tempa - s->d2 * t2 - s->d3 * t3 - s->d4 * t4;
        tempe = tempe + s->bstar * s->cc5 * (sin(mm) - s->sinmao);
        templ = templ + s->t3cof * t3 + t4 * (s->t4cof + t * s->t5cof);
    }

    nm = s->no_unkozai;
    em = s->ecco;
    inclm = s->inclo;
    if (s->method == 'd')
        dspace(s, t, &em, &argpm, &inclm, &mm, &nodem, &nm);

    if (nm <= 0.0)
        return SC_SGP4_EMEAN_MOTION;

    am = pow((s->xke / nm), X2O3) * tempa * tempa;
    nm = s->xke / pow(am, 1.5);
    em = em - tempe;

    if (em >= 1.0 || em < -0.001)
        return SC_SGP4_EMEAN_ECC;
    if (em < 1.0e-6)
        em = 1.0e-6;
    mm = mm + s->no_unkozai * templ;
    xlm = mm + argpm + nodem;

    nodem = fmod(nodem, TWOPI);
    argpm = fmod_floor(argpm, TWOPI);
    xlm = fmod_floor(xlm, TWOPI);
    mm = fmod_floor(xlm - argpm - nodem, TWOPI);

    /* lunar-solar periodics */
    ep = em;
    xincp = inclm;
    argpp = argpm;
    nodep = nodem;
    mp = mm;
    sinip = sin(inclm);
    cosip = cos(inclm);
    aycof = s->aycof;
    xlcof = s->xlcof;
    con41 = s->con41;
    x1mth2 = s->x1mth2;
    x7thm1 = s->x7thm1;
    if (s->method == 'd') {
        dpper(s, t, &ep, &xincp, &nodep, &argpp, &mp);
        if (xincp < 0.0) {
            xincp = -xincp;
            nodep = nodep + SGP4_PI;
            argpp = argpp - SGP4_PI;
        }
        if (ep < 0.0 || ep > 1.0)
            return SC_SGP4_EPERT_ECC;
        /* the long-period coefficients on the perturbed inclination */
        sinip = sin(xincp);
        cosip = cos(xincp);
        aycof = -0.5 * s->j3oj2 * sinip;
        if (fabs(cosip + 1.0) > 1.5e-12)
            xlcof = -0.25 * s->j3oj2 * sinip * (3.0 + 5.0 * cosip) / (1.0 + cosip);
        else
            xlcof = -0.25 * s->j3oj2 * sinip * (3.0 + 5.0 * cosip) / TEMP4;
    }

    /* long-period periodics */
    axnl = ep * cos(argpp);
    temp = 1.0 / (am * (1.0 - ep * ep));
    aynl = ep * sin(argpp) + temp * aycof;
    xl = mp + argpp + nodep + temp * xlcof * axnl;

    /* Kepler's equation, in the reference's at most 10 damped steps */
    u = fmod_floor(xl - nodep, TWOPI);
    eo1 = u;
    tem5 = 9999.9;
    ktr = 1;
    while (fabs(tem5) >= 1.0e-12 && ktr <= 10) {
        sineo1 = sin(eo1);
        coseo1 = cos(eo1);
        tem5 = 1.0 - coseo1 * axnl - sineo1 * aynl;
        tem5 = (u - aynl * coseo1 + axnl * sineo1 - eo1) / tem5;
        if (fabs(tem5) >= 0.95)
            tem5 = tem5 > 0.0 ? 0.95 : -0.95;
        eo1 = eo1 + tem5;
        ktr = ktr + 1;
    }

    /* short-period preliminaries */
    ecose = axnl * coseo1 + aynl * sineo1;
    esine = axnl * sineo1 - aynl * coseo1;
    el2 = axnl * axnl + aynl * aynl;
    pl = am * (1.0 - el2);
    if (pl < 0.0)
        return SC_SGP4_ESEMILATUS;

    rl = am * (1.0 - ecose);
    rdotl = sqrt(am) * esine / rl;
    rvdotl = sqrt(pl) / rl;
    betal = sqrt(1.0 - el2);
    temp = esine / (1.0 + betal);
    sinu = am / rl * (sineo1 - aynl - axnl * temp);
    cosu = am / rl * (coseo1 - axnl + aynl * temp);
    su = atan2(sinu, cosu);
    sin2u = (cosu + cosu) * sinu;
    cos2u = 1.0 - 2.0 * sinu * sinu;
    temp = 1.0 / pl;
    temp1 = 0.5 * s->j2 * temp;
    temp2 = temp1 * temp;

    /* short-period periodics */
    if (s->method == 'd') {
        double cosisq = cosip * cosip;
        con41 = 3.0 * cosisq - 1.0;
        x1mth2 = 1.0 - cosisq;
        x7thm1 = 7.0 * cosisq - 1.0;
    }
    mrt = rl * (1.0 - 1.5 * temp2 * betal * con41) + 0.5 * temp1 * x1mth2 * cos2u;
    su = su - 0.25 * temp2 * x7thm1 * sin2u;
    xnode = nodep + 1.5 * temp2 * cosip * sin2u;
    xinc = xincp + 1.5 * temp2 * cosip * sinip * cos2u;
    mvt = rdotl - nm * temp1 * x1mth2 * sin2u / s->xke;
    rvdot = rvdotl + nm * temp1 * (x1mth2 * cos2u + 1.5 * con41) / s->xke;

    /* orientation */
    sinsu = sin(su);
    cossu = cos(su);
    snod = sin(xnode);
    cnod = cos(xnode);
    sini = sin(xinc);
    cosi = cos(xinc);
    xmx = -snod * cosi;
    xmy = cnod * cosi;
    ux = xmx * sinsu + cnod * cossu;
    uy = xmy * sinsu + snod * cossu;
    uz = sini * sinsu;
    vx = xmx * cossu - cnod * sinsu;
    vy = xmy * cossu - snod * sinsu;
    vz = sini * cossu;

    mr = mrt * s->radiusearthkm;
    r[0] = mr * ux;
    r[1] = mr * uy;
    r[2] = mr * uz;
    v[0] = (mvt * ux + rvdot * vx) * vkmpersec;
    v[1] = (mvt * uy + rvdot * vy) * vkmpersec;
    v[2] = (mvt * uz + rvdot * vz) * vkmpersec;

    /* below the surface (in the theory's Earth radii): decayed */
    return mrt < 1.0 ? SC_SGP4_EDECAYED : SC_SGP4_OK;
}

/* ------------------------------------------------------------------------ */
/* initl: the Brouwer mean motion and the epoch's auxiliary quantities */

typedef struct {
    double ao, con42, cosio, cosio2, eccsq, omeosq, posq, rp, rteosq, sinio;
} initl_out;

static void
initl(double epoch, sc_sgp4 *s, initl_out *o)
{
    double ak, d1, del, adel, po, no = s->tle.no_kozai_rad_min;

    o->eccsq = s->ecco * s->ecco;
    o->omeosq = 1.0 - o->eccsq;
    o->rteosq = sqrt(o->omeosq);
    o->cosio = cos(s->inclo);
    o->cosio2 = o->cosio * o->cosio;

    /* un-Kozai the mean motion */
    ak = pow(s->xke / no, X2O3);
    d1 = 0.75 * s->j2 * (3.0 * o->cosio2 - 1.0) / (o->rteosq * o->omeosq);
    del = d1 / (ak * ak);
    adel = ak * (1.0 - del * del - del * (1.0 / 3.0 + 134.0 * del * del / 81.0));
    del = d1 / (adel * adel);
    no = no / (1.0 + del);
    s->no_unkozai = no;

    o->ao = pow(s->xke / no, X2O3);
    o->sinio = sin(s->inclo);
    po = o->ao * o->omeosq;
    o->posq = po * po;
    o->con42 = 1.0 - 5.0 * o->cosio2;
    s->con41 = -o->con42 - o->cosio2 - o->cosio2;
    o->rp = o->ao * (1.0 - s->ecco);
    s->method = 'n';

    if (s->opsmode == SC_SGP4_AFSPC) {
        /* AFSPC's sidereal time: from whole days since 1970 Jan 0 */
        const double c1 = 1.72027916940703639e-2; /* rad/day */
        const double thgr70 = 1.7321343856509374; /* rad */
        const double fk5r = 5.07551419432269442e-15; /* rad/day^2 */
        double ts70 = epoch - 7305.0;
        double ds70 = floor(ts70 + 1.0e-8);
        double tfrac = ts70 - ds70;
        double c1p2p = c1 + TWOPI;
        s->gsto = fmod_floor(thgr70 + c1 * ds70 + c1p2p * tfrac + ts70 * ts70 * fk5r, TWOPI);
        if (s->gsto < 0.0)
            s->gsto = s->gsto + TWOPI;
    } else {
        s->gsto = sc_sgp4_gstime(epoch + JD_1950);
    }
}

/* ------------------------------------------------------------------------ */
/* sgp4init */

static int
tle_finite(const sc_tle *t)
{
    return isfinite(t->jd_epoch) && isfinite(t->jd_epoch_frac) && isfinite(t->bstar) &&
           isfinite(t->inclo_rad) && isfinite(t->nodeo_rad) && isfinite(t->ecco) &&
           isfinite(t->argpo_rad) && isfinite(t->mo_rad) && isfinite(t->no_kozai_rad_min);
}

int
sc_sgp4_init(sc_sgp4 *s, const sc_tle *tle, int gravity, int opsmode, int *err)
{
    sc_sgp4 w;
    initl_out il;
    double epoch, ss, qzms2ttemp, qzms2t, r[3], v[3];
    int e;

    if (!s || !tle || !tle_finite(tle) ||
        (opsmode != SC_SGP4_IMPROVED && opsmode != SC_SGP4_AFSPC))
        return SC_EINVAL;
    memset(&w, 0, sizeof w);
    if (gravconst(gravity, &w) != SC_OK)
        return SC_EINVAL;
    w.tle = *tle;
    w.gravity = gravity;
    w.opsmode = opsmode;
    w.method = 'n';
    w.bstar = tle->bstar;
    w.ecco = tle->ecco;
    w.argpo = tle->argpo_rad;
    w.inclo = tle->inclo_rad;
    w.mo = tle->mo_rad;
    w.nodeo = tle->nodeo_rad;
    /* as the reference forms it: the Julian date first, so the epoch is
     * that double's (within 2.3e-10 day of the TLE's); the verification
     * set's output depends on that rounding (4e-6 km at the epoch of its
     * highly eccentric 23333) */
    epoch = (tle->jd_epoch + tle->jd_epoch_frac) - JD_1950;
    w.epoch_days_1950 = epoch;

    /* elements the theory has no orbit for (the reference would compute
     * NaN or fail in sqrt or pow): refused with the code of the
     * propagation's own checks */
    if (!(tle->ecco >= 0.0 && tle->ecco < 1.0))
        w.elerr = SC_SGP4_EMEAN_ECC;
    else if (!(tle->no_kozai_rad_min > 0.0))
        w.elerr = SC_SGP4_EMEAN_MOTION;
    if (w.elerr) {
        *s = w;
        if (err)
            *err = w.elerr;
        return SC_EDOMAIN;
    }

    ss = 78.0 / w.radiusearthkm + 1.0;
    qzms2ttemp = (120.0 - 78.0) / w.radiusearthkm;
    qzms2t = qzms2ttemp * qzms2ttemp * qzms2ttemp * qzms2ttemp;

    initl(epoch, &w, &il);

    {
        double sfour = ss, qzms24 = qzms2t, perige, pinvsq, tsi, etasq, eeta, psisq;
        double coef, coef1, cc2, cc3, cosio4, temp1, temp2, temp3, xhdot1, xpidot, delmotemp;
        double ao = il.ao, cosio = il.cosio, cosio2 = il.cosio2, sinio = il.sinio;
        double omeosq = il.omeosq, rteosq = il.rteosq;

        w.isimp = 0;
        if (il.rp < 220.0 / w.radiusearthkm + 1.0)
            w.isimp = 1;
        perige = (il.rp - 1.0) * w.radiusearthkm;

        /* perigees below 156 km: s and qoms2t altered */
        if (perige < 156.0) {
            double qzms24temp;
            sfour = perige - 78.0;
            if (perige < 98.0)
                sfour = 20.0;
            qzms24temp = (120.0 - sfour) / w.radiusearthkm;
            qzms24 = qzms24temp * qzms24temp * qzms24temp * qzms24temp;
            sfour = sfour / w.radiusearthkm + 1.0;
        }
        pinvsq = 1.0 / il.posq;

        tsi = 1.0 / (ao - sfour);
        w.eta = ao * w.ecco * tsi;
        etasq = w.eta * w.eta;
        eeta = w.ecco * w.eta;
        psisq = fabs(1.0 - etasq);
        coef = qzms24 * pow(tsi, 4.0);
        coef1 = coef / pow(psisq, 3.5);
        cc2 = coef1 * w.no_unkozai *
              (ao * (1.0 + 1.5 * etasq + eeta * (4.0 + etasq)) +
               0.375 * w.j2 * tsi / psisq * w.con41 * (8.0 + 3.0 * etasq * (8.0 + etasq)));
        w.cc1 = w.bstar * cc2;
        cc3 = 0.0;
        if (w.ecco > 1.0e-4)
            cc3 = -2.0 * coef * tsi * w.j3oj2 * w.no_unkozai * sinio / w.ecco;
        w.x1mth2 = 1.0 - cosio2;
        w.cc4 = 2.0 * w.no_unkozai * coef1 * ao * omeosq *
                (w.eta * (2.0 + 0.5 * etasq) + w.ecco * (0.5 + 2.0 * etasq) -
                 w.j2 * tsi / (ao * psisq) *
                     (-3.0 * w.con41 * (1.0 - 2.0 * eeta + etasq * (1.5 - 0.5 * eeta)) +
                      0.75 * w.x1mth2 * (2.0 * etasq - eeta * (1.0 + etasq)) *
                          cos(2.0 * w.argpo)));
        w.cc5 = 2.0 * coef1 * ao * omeosq * (1.0 + 2.75 * (etasq + eeta) + eeta * etasq);
        cosio4 = cosio2 * cosio2;
        temp1 = 1.5 * w.j2 * pinvsq * w.no_unkozai;
        temp2 = 0.5 * temp1 * w.j2 * pinvsq;
        temp3 = -0.46875 * w.j4 * pinvsq * pinvsq * w.no_unkozai;
        w.mdot = w.no_unkozai + 0.5 * temp1 * rteosq * w.con41 +
                 0.0625 * temp2 * rteosq * (13.0 - 78.0 * cosio2 + 137.0 * cosio4);
        w.argpdot = (-0.5 * temp1 * il.con42 +
                     0.0625 * temp2 * (7.0 - 114.0 * cosio2 + 395.0 * cosio4) +
                     temp3 * (3.0 - 36.0 * cosio2 + 49.0 * cosio4));
        xhdot1 = -temp1 * cosio;
        w.nodedot = xhdot1 + (0.5 * temp2 * (4.0 - 19.0 * cosio2) +
                              2.0 * temp3 * (3.0 - 7.0 * cosio2)) *
                                 cosio;
        xpidot = w.argpdot + w.nodedot;
        w.omgcof = w.bstar * cc3 * cos(w.argpo);
        w.xmcof = 0.0;
        if (w.ecco > 1.0e-4)
            w.xmcof = -X2O3 * coef * w.bstar / eeta;
        w.nodecf = 3.5 * omeosq * xhdot1 * w.cc1;
        w.t2cof = 1.5 * w.cc1;
        if (fabs(cosio + 1.0) > 1.5e-12)
            w.xlcof = -0.25 * w.j3oj2 * sinio * (3.0 + 5.0 * cosio) / (1.0 + cosio);
        else
            w.xlcof = -0.25 * w.j3oj2 * sinio * (3.0 + 5.0 * cosio) / TEMP4;
        w.aycof = -0.5 * w.j3oj2 * sinio;
        delmotemp = 1.0 + w.eta * cos(w.mo);
        w.delmo = delmotemp * delmotemp * delmotemp;
        w.sinmao = sin(w.mo);
        w.x7thm1 = 7.0 * cosio2 - 1.0;

        /* deep space: periods of 225 min and more */
        if (2 * SGP4_PI / w.no_unkozai >= 225.0) {
            dscom_out o;
            w.method = 'd';
            w.isimp = 1;
            dscom(epoch, w.ecco, w.argpo, 0.0, w.inclo, w.nodeo, w.no_unkozai, &w, &o);
            /* the reference's dpper at initialisation leaves the elements
             * unchanged: not called */
            dsinit(&o, il.eccsq, xpidot, &w);
        }

        if (w.isimp != 1) {
            double cc1sq = w.cc1 * w.cc1, temp;
            w.d2 = 4.0 * ao * tsi * cc1sq;
            temp = w.d2 * tsi * w.cc1 / 3.0;
            w.d3 = (17.0 * ao + sfour) * temp;
            w.d4 = 0.5 * temp * ao * tsi * (221.0 * ao + 31.0 * sfour) * w.cc1;
            w.t3cof = w.d2 + 2.0 * cc1sq;
            w.t4cof = 0.25 * (3.0 * w.d3 + w.cc1 * (12.0 * w.d2 + 10.0 * cc1sq));
            w.t5cof = 0.2 * (3.0 * w.d4 + 12.0 * w.cc1 * w.d3 + 6.0 * w.d2 * w.d2 +
                             15.0 * cc1sq * (2.0 * w.d2 + cc1sq));
        }
    }

    /* the reference's closing propagation to the epoch */
    e = sgp4_at(&w, 0.0, r, v);
    *s = w;
    if (err)
        *err = e;
    return e == SC_SGP4_OK ? SC_OK : SC_EDOMAIN;
}

/* ------------------------------------------------------------------------ */

int
sc_sgp4_propagate(const sc_sgp4 *s, double tsince_min, double r_km[3], double v_km_s[3],
                  int *err)
{
    double r[3], v[3];
    int e;

    if (!s || !r_km || !v_km_s || !isfinite(tsince_min))
        return SC_EINVAL;
    e = s->elerr ? s->elerr : sgp4_at(s, tsince_min, r, v);
    if (err)
        *err = e;
    if (e == SC_SGP4_OK || e == SC_SGP4_EDECAYED) {
        memcpy(r_km, r, sizeof r);
        memcpy(v_km_s, v, sizeof v);
    }
    return e == SC_SGP4_OK ? SC_OK : SC_EDOMAIN;
}

/* ------------------------------------------------------------------------ */
/* TEME -> ITRS */

/* GMST of IAU 1982 (rad, [0, 2 pi)) from a two-part UT1 Julian date: the
 * polynomial of sc_sgp4_gstime with the whole days of 86400 s each left
 * out before they are added (exact for any split of the date) */
static double
gmst82_2(double jd1, double jd2)
{
    const double sec_rad = TWOPI / 86400.0;
    double du = (jd1 - 2451545.0) + jd2; /* days from J2000 */
    double t = du / 36525.0;
    double fday = fmod(jd1 - 2451545.0, 1.0) + fmod(jd2, 1.0);
    double gmst_s = 67310.54841 + 86400.0 * fday +
                    (8640184.812866 + (0.093104 - 6.2e-6 * t) * t) * t;
    return fmod_floor(gmst_s * sec_rad, TWOPI);
}

void
sc_sgp4_teme_to_itrs(double jd_ut1_1, double jd_ut1_2, double xp_rad, double yp_rad,
                     const double r_teme[3], const double v_teme[3], double r_itrs[3],
                     double v_itrs[3])
{
    double g = gmst82_2(jd_ut1_1, jd_ut1_2), cg = cos(g), sg = sin(g);
    double cx = cos(xp_rad), sx = sin(xp_rad), cy = cos(yp_rad), sy = sin(yp_rad);
    double w[3][3], rp[3], vp[3];
    int i;

    /* PEF: R3(GMST) r, R3(GMST) v - w x r_pef */
    rp[0] = cg * r_teme[0] + sg * r_teme[1];
    rp[1] = -sg * r_teme[0] + cg * r_teme[1];
    rp[2] = r_teme[2];
    vp[0] = cg * v_teme[0] + sg * v_teme[1] + OMEGA_EARTH_RAD_S * rp[1];
    vp[1] = -sg * v_teme[0] + cg * v_teme[1] - OMEGA_EARTH_RAD_S * rp[0];
    vp[2] = v_teme[2];

    /* W = R1(-yp) R2(-xp) */
    w[0][0] = cx;
    w[0][1] = 0.0;
    w[0][2] = sx;
    w[1][0] = sx * sy;
    w[1][1] = cy;
    w[1][2] = -sy * cx;
    w[2][0] = -sx * cy;
    w[2][1] = sy;
    w[2][2] = cx * cy;
    for (i = 0; i < 3; i++) {
        r_itrs[i] = w[i][0] * rp[0] + w[i][1] * rp[1] + w[i][2] * rp[2];
        v_itrs[i] = w[i][0] * vp[0] + w[i][1] * vp[1] + w[i][2] * vp[2];
    }
}
