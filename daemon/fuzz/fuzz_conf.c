/*
 * fuzz_conf.c - libFuzzer harness for selfcald.conf's reader
 * (daemon/scd_conf.c: scd_conf_load_text, inih's ini_parse_stream over
 * the text, the key table, the [io] keys checked by scd_units).  The
 * bytes up to the first NUL are the file's text.  Contract checked: the
 * status is 0 or -1; -1 with "NAME:LINE: ..." (or "NAME: ...") in err;
 * 0 with every numeric key checked here inside its documented range
 * (docs/daemon.md, the key table), estimate_dt 0 (refused), the backend
 * one of SCD_CORR_*, 0..SCD_CONF_IO_MAX [io] keys, every string
 * NUL-terminated, the preprocessing rounds 1..20; a configuration never
 * needs a restart against itself, and the write-back policy it sets
 * decides a sample input with finite corrections.  Built and run by
 * daemon/fuzz/run.sh.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scd_conf.h"
#include "selfcal/wbpolicy.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MRAD 1e-3

/* the value must lie in [lo, hi] (the key table's, in internal units) */
static void
in_range(double x, double lo, double hi, const char *what)
{
    if (!(x >= lo && x <= hi)) {
        fprintf(stderr, "%s = %.17g outside [%g, %g]\n", what, x, lo, hi);
        abort();
    }
}

static void
terminated(const char *s, size_t n)
{
    if (memchr(s, '\0', n) == NULL)
        abort();
}

static void
check_ok(const scd_config *c)
{
    static const double max_sigma[SC_WB_N][2] = {{1e-4, 1e3}, {1e-6 * MRAD, 10 * MRAD},
                                                {1e-6 * MRAD, 10 * MRAD}, {1e-9, 1}};
    static const double max_step[SC_WB_N][2] = {{1e-3, 1e4}, {1e-6 * MRAD, 100 * MRAD},
                                               {1e-6 * MRAD, 100 * MRAD}, {1e-9, 10}};
    char what[128];
    sc_wb_input in;
    sc_wb_decision d;
    int k;
    terminated(c->path, sizeof c->path);
    terminated(c->state_dir, sizeof c->state_dir);
    terminated(c->control_socket, sizeof c->control_socket);
    terminated(c->control_group, sizeof c->control_group);
    terminated(c->leap_seconds, sizeof c->leap_seconds);
    terminated(c->corr_file, sizeof c->corr_file);
    in_range(c->lat_deg, -90, 90, "lat_deg");
    in_range(c->lon_deg, -360, 360, "lon_deg");
    in_range(c->h_m, -1000, 10000, "h_m");
    in_range(c->worker_queue, 1, 64, "worker_queue");
    in_range((double)c->max_pass_points, 1000, 2e6, "max_pass_points");
    in_range(c->status_interval_s, 0.1, 3600, "status_interval_s");
    in_range(c->read_batch_ms, 0, 200, "read_batch_ms");
    in_range(c->max_iter, 1, 1000, "max_iter");
    in_range(c->sigma[0], 1e-4, 1e4, "sigma_range_m");
    in_range(c->sigma[1], 1e-5 * MRAD, 100 * MRAD, "sigma_az");
    in_range(c->sigma[2], 1e-5 * MRAD, 100 * MRAD, "sigma_el");
    in_range(c->normal_point_s, 0, 60, "normal_point_s");
    in_range(c->fusion_forget_days, 0, 36500, "forget_days");
    in_range(c->fusion_gate_chi2, 0, 1000, "gate_chi2");
    in_range(c->fusion_confirm_n, 0, 100, "confirm_n");
    in_range(c->wb.k_sigma, 1, 100, "k_sigma");
    in_range(c->wb_retries, 0, 10, "retries");
    for (k = 0; k < SC_WB_N; k++) {
        snprintf(what, sizeof what, "max_sigma[%d]", k);
        in_range(c->wb.max_sigma[k], max_sigma[k][0], max_sigma[k][1], what);
        snprintf(what, sizeof what, "max_step[%d]", k);
        in_range(c->wb.max_step[k], max_step[k][0], max_step[k][1], what);
    }
    if (c->estimate_dt != 0 || c->corr_backend < SCD_CORR_NONE || c->corr_backend > SCD_CORR_IO)
        abort();
    if (c->n_io < 0 || c->n_io > SCD_CONF_IO_MAX)
        abort();
    for (k = 0; k < c->n_io; k++) {
        terminated(c->io[k].key, sizeof c->io[k].key);
        terminated(c->io[k].value, sizeof c->io[k].value);
    }
    in_range(c->prep.iterations, 1, 20, "prep.iterations");
    if (scd_conf_restart_needed(c, c, what, sizeof what) != 0)
        abort();
    /* the policy as configured, on a precise estimate of a 10 m, 1 mrad bias */
    memset(&in, 0, sizeof in);
    for (k = 0; k < SC_WB_N; k++) {
        in.b[k] = k == 0 ? 10.0 : k < 3 ? 1e-3 : 0.0;
        in.sigma[k] = k == 0 ? 0.01 : k < 3 ? 1e-7 : 1e30;
    }
    in.n_passes = 50;
    in.n_recent_agree = 50;
    if (sc_wb_decide(&c->wb, &in, &d) >= 0) {
        if (d.action < SC_WB_NONE || d.action > SC_WB_REFUSE)
            abort();
        for (k = 0; k < SC_WB_N; k++)
            if (!isfinite(d.c_new[k]))
                abort();
    }
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static scd_config c;
    char err[SCD_CONF_MSG_MAX], *text;
    int st;
    if (!(text = malloc(size + 1)))
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    memset(err, 'x', sizeof err);
    st = scd_conf_load_text(text, "fuzz.conf", &c, err, sizeof err);
    free(text);
    if (st == -1) {
        if (memchr(err, '\0', sizeof err) == NULL || strncmp(err, "fuzz.conf", 9) != 0) {
            fprintf(stderr, "error message: %.80s\n", err);
            abort();
        }
        return 0;
    }
    if (st != 0)
        abort();
    check_ok(&c);
    return 0;
}
