/*
 * fuzz_fuse.c - libFuzzer harness for the fusion loader (daemon/scd_fuse.c
 * fed from a state file, as at start-up): the bytes after the first four
 * are a passes.txt, sealed with a valid "end N CRC" line by the harness
 * and parsed by scd_state_parse; the first four choose the [fusion]
 * configuration (forgetting time, chi2 gate, confirm_n).  Every parsed
 * record goes through scd_fuse_add, then scd_fuse_input and the write-back
 * policy (sc_wb_decide with its defaults and corrections 0).
 * Contract checked: scd_fuse_add returns an SC_FUSE_* outcome or < 0 and
 * sets agree to -1, 0 or 1 (-1 exactly when refused); the merged count
 * never exceeds the passes added; scd_fuse_input returns 0 or < 0, and on
 * 0 the fused biases and their sigmas are finite, the sigmas >= 0 (1e30
 * for a component not estimated); the policy then returns a valid
 * action and finite corrections.  Built and run by daemon/fuzz/run.sh.
 */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "scd_conf.h"
#include "scd_fuse.h"
#include "scd_state.h"
#include "selfcal/fusion.h"
#include "selfcal/wbpolicy.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static scd_pass_rec P[SCD_STATE_MAX_PASSES];

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static scd_config c;
    char err[512], *text;
    double zero[SC_WB_N] = {0.0, 0.0, 0.0, 0.0};
    sc_wb_input in;
    sc_wb_config wc;
    sc_wb_decision d;
    long first = 0, last = 0;
    int n = 0, i, k, added = 0, st;
    if (size < 4)
        return 0;
    scd_conf_defaults(&c);
    c.fusion_forget_days = data[0] < 128 ? 0.0 : (double)(data[0] - 127);   /* 0, 1..128 d */
    c.fusion_gate_chi2 = data[1] < 128 ? 0.0 : (double)(data[1] - 127) * 0.5;
    c.fusion_confirm_n = data[2] % 6;
    if (!(text = fuzz_state_text(data + 4, size - 4, 1)))
        return 0;
    st = scd_state_parse(text, "fuzz.txt", P, &n, NULL, NULL, err, sizeof err);
    free(text);
    if (st < 0)
        return 0;
    if (scd_fuse_init(&c) < 0)
        abort(); /* the defaults are a good configuration */
    for (i = 0; i < n; i++) {
        double chi2 = 0.0;
        int out = scd_fuse_add(&P[i], &chi2);
        if (out >= 0) {
            if (out > SC_FUSE_RESTARTED || (P[i].agree != 0 && P[i].agree != 1))
                abort();
            added++;
        } else if (P[i].agree != -1) {
            abort();
        }
    }
    if (scd_fuse_state()->n_merged < 0 || scd_fuse_state()->n_merged > added)
        abort();
    st = scd_fuse_input(zero, &in, &first, &last);
    if (st < 0)
        return 0;
    if (st != 0)
        abort();
    for (k = 0; k < SC_WB_N; k++)
        if (!isfinite(in.b[k]) || !isfinite(in.sigma[k]) || !(in.sigma[k] >= 0.0)) {
            fprintf(stderr, "fused component %d: b %g sigma %g\n", k, in.b[k], in.sigma[k]);
            abort();
        }
    sc_wb_defaults(&wc);
    if (sc_wb_decide(&wc, &in, &d) < 0)
        return 0;
    if (d.action < SC_WB_NONE || d.action > SC_WB_REFUSE)
        abort();
    for (k = 0; k < SC_WB_N; k++)
        if (!isfinite(d.c_new[k]))
            abort();
    scd_fuse_fini();
    return 0;
}
