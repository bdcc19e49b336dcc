/*
 * eopopt.c - the tools' --eop FILE (eopopt.h).
 */
#include "eopopt.h"

#include <stdio.h>
#include <string.h>

#include "selfcal/constants.h"

int
eopopt_load(eopopt *e, const char *prog)
{
    char err[400];
    if (!e->path || e->loaded)
        return 0;
    if (eop_load(e->path, &e->t, err, sizeof err) < 0) {
        fprintf(stderr, "%s: --eop %s\n", prog, err);
        return -1;
    }
    e->loaded = 1;
    return 0;
}

int
eopopt_at(eopopt *e, const char *prog, const sc_leap_table *lt, sc_epoch t, double *dut1_s,
          double *xp_arcsec, double *yp_arcsec)
{
    eop_value v;
    int q;
    *dut1_s = e->dut1_s;
    *xp_arcsec = e->pole_arcsec[0];
    *yp_arcsec = e->pole_arcsec[1];
    e->last_quality = EOP_OBSERVED;
    if (!e->path)
        return 0;
    if (eopopt_load(e, prog) < 0 || (q = eop_at(&e->t, lt, t, &v)) < 0) {
        fprintf(stderr, "%s: --eop %s: no values at this epoch\n", prog, e->path);
        return -1;
    }
    e->last_quality = q;
    if (q != EOP_OBSERVED && q >= 0 && q < 4 && !e->warned[q]) {
        e->warned[q] = 1;
        if (q == EOP_PREDICTED)
            fprintf(stderr, "%s: warning: --eop %s: values past the last observed day are "
                    "predictions\n", prog, e->path);
        else
            fprintf(stderr, "%s: warning: --eop %s: an epoch %s by %.1f days: its nearest "
                    "day's values are used\n", prog, e->path, eop_quality_text(q),
                    v.days_outside);
    }
    if (!e->dut1_given)
        *dut1_s = v.dut1_s;
    if (!e->pole_given) {
        *xp_arcsec = v.xp_rad / SC_ARCSEC_RAD;
        *yp_arcsec = v.yp_rad / SC_ARCSEC_RAD;
    }
    return 0;
}

void
eopopt_free(eopopt *e)
{
    if (e->loaded)
        eop_free(&e->t);
    e->loaded = 0;
}
