/* pipeline.c - see pipeline.h */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "selfcal/constants.h"
#include "selfcal/status.h"

void
pipeline_pass_config(const prepconf *pc, sc_pass_config *c)
{
    c->prep_enable = 1;
    c->prep = pc->prep;
    c->max_rounds = pc->iterations;
    c->round_tol_sigma = pc->round_tol_sigma;
    c->first_min_el_rad = pc->first_min_el_rad;
}

static const char *
onoff(int x)
{
    return x ? "on" : "off";
}

/* the lines of pipeline_print_result: the statistics s of the last of
 * `rounds` runs, at E0 e0 and R0 r0, configured as c */
static void
print_stats(FILE *f, const sc_prep_stats *s, int rounds, double e0, double r0,
            const sc_prep_config *c)
{
    fprintf(f, "  preprocessing (%d round(s), last with E0 %+.6f mrad, R0 %+.3f m): "
            "%d of %d points usable\n", rounds, e0 * 1e3, r0, s->n_usable, s->n_in);
    fprintf(f, "    1 unwrap %s: %d crossings of north, %d points above the keyhole\n",
            onoff(c->unwrap.enable), s->unwrap.n_crossings, s->unwrap.n_keyhole);
    fprintf(f, "    2 noise %s: variate differences (k=%d) %.4f m %.6f %.6f mrad; fit "
            "residuals %.4f m %.6f %.6f mrad\n", onoff(c->noise.enable), c->noise.diff_order,
            s->noise.sigma_vd[0], s->noise.sigma_vd[1] * 1e3, s->noise.sigma_vd[2] * 1e3,
            s->noise.sigma_fit[0], s->noise.sigma_fit[1] * 1e3, s->noise.sigma_fit[2] * 1e3);
    fprintf(f, "    3 outliers %s: replaced %d/%d/%d, cut %d/%d/%d in %d runs (R/A/E)\n",
            onoff(c->outlier.enable), s->outlier.n_replaced[0], s->outlier.n_replaced[1],
            s->outlier.n_replaced[2], s->outlier.n_cut[0], s->outlier.n_cut[1],
            s->outlier.n_cut[2], s->outlier.n_runs_cut);
    if (c->outlier.enable)
        fprintf(f, "      %s test sigma %.4f m%s %.6f%s %.6f%s mrad (floor %.4f m %.6f %.6f "
                "mrad; * = the floor, above the estimate)\n",
                c->outlier.method == SC_PREP_OUTLIER_POLY ? "k-sigma" : "Hampel",
                s->outlier.sigma_used[0], s->outlier.floor_active[0] ? "*" : "",
                s->outlier.sigma_used[1] * 1e3, s->outlier.floor_active[1] ? "*" : "",
                s->outlier.sigma_used[2] * 1e3, s->outlier.floor_active[2] ? "*" : "",
                s->outlier.sigma_floor[0], s->outlier.sigma_floor[1] * 1e3,
                s->outlier.sigma_floor[2] * 1e3);
    fprintf(f, "    4 systematic %s: %d points corrected (max %.4f m, %.6f / %.6f mrad), "
            "%d above the limit\n", onoff(c->syst.enable), s->syst.n_changed,
            s->syst.max_drange_m, s->syst.max_daz_rad * 1e3, s->syst.max_del_rad * 1e3,
            s->syst.n_flagged);
    fprintf(f, "    5 time tags %s: shifted %+.9f s (%d points)\n", onoff(c->time.enable),
            s->time.shift_s, s->time.n_changed);
    fprintf(f, "    6 refraction %s (%s%s): N0 %.2f, %d points corrected (max %.4f mrad, "
            "%.3f m), %d out of range\n", onoff(c->refr.enable),
            c->refr.model == SC_PREP_REFR_RAY ? "ray trace" : "P.834 + Saastamoinen",
            c->refr.iono ? " + ionosphere" : "", s->refr.n0_units, s->refr.n_changed,
            s->refr.max_del_rad * 1e3, s->refr.max_drange_m, s->refr.n_out_of_range);
    if (c->refr.met)
        fprintf(f, "      meteorology from a series: %d record(s) used, the farthest %.0f s from "
                "its observation\n", s->refr.n_met_used, s->refr.max_met_age_s);
    fprintf(f, "    7 cut-off %s: %d points below %.2f deg, %d below the solve's %.2f deg\n",
            onoff(c->cutoff.enable), s->cutoff.n_cut, c->cutoff.min_el_rad / SC_DEG_RAD,
            s->cutoff.n_solve_cut, c->cutoff.solve_min_el_rad / SC_DEG_RAD);
}

void
pipeline_print_result(FILE *f, const sc_pass_result *r, const sc_pass_config *c)
{
    print_stats(f, &r->prep, r->prep_rounds, r->prep_el_bias_rad, r->prep_range_bias_m,
                &c->prep);
}

static void
triple(jsonw *w, const char *key, const double v[3], double fa)
{
    jsonw_object(w, key);
    jsonw_num(w, "range_m", v[0]);
    jsonw_num(w, "azimuth_mrad", v[1] * fa);
    jsonw_num(w, "elevation_mrad", v[2] * fa);
    jsonw_end(w);
}

static void
itriple(jsonw *w, const char *key, const int v[3])
{
    jsonw_object(w, key);
    jsonw_int(w, "range", v[0]);
    jsonw_int(w, "azimuth", v[1]);
    jsonw_int(w, "elevation", v[2]);
    jsonw_end(w);
}

static void
json_steps_1_3(jsonw *w, const sc_prep_stats *s, const sc_prep_config *c)
{
    jsonw_object(w, "unwrap");
    jsonw_bool(w, "enabled", c->unwrap.enable);
    jsonw_int(w, "crossings", s->unwrap.n_crossings);
    jsonw_int(w, "keyhole_points", s->unwrap.n_keyhole);
    jsonw_end(w);
    jsonw_object(w, "noise");
    jsonw_bool(w, "enabled", c->noise.enable);
    jsonw_int(w, "diff_order", c->noise.diff_order);
    triple(w, "sigma_variate_difference", s->noise.sigma_vd, 1e3);
    triple(w, "sigma_fit_residual", s->noise.sigma_fit, 1e3);
    triple(w, "sigma_first_pass_robust", s->noise_first.sigma_mad, 1e3);
    jsonw_num(w, "step_s", s->noise.step_s);
    jsonw_end(w);
    jsonw_object(w, "outliers");
    jsonw_bool(w, "enabled", c->outlier.enable);
    jsonw_str(w, "method", c->outlier.method == SC_PREP_OUTLIER_POLY ? "poly" : "hampel");
    itriple(w, "replaced", s->outlier.n_replaced);
    itriple(w, "cut", s->outlier.n_cut);
    jsonw_int(w, "runs_cut", s->outlier.n_runs_cut);
    jsonw_int(w, "unfit_points", s->outlier.n_unfit);
    triple(w, "sigma_used", s->outlier.sigma_used, 1e3);
    triple(w, "sigma_floor", s->outlier.sigma_floor, 1e3);
    jsonw_object(w, "floor_active");
    jsonw_bool(w, "range", s->outlier.floor_active[0]);
    jsonw_bool(w, "azimuth", s->outlier.floor_active[1]);
    jsonw_bool(w, "elevation", s->outlier.floor_active[2]);
    jsonw_end(w);
    jsonw_end(w);
}

static void
json_steps_4_7(jsonw *w, const sc_prep_stats *s, const sc_prep_config *c)
{
    jsonw_object(w, "systematic");
    jsonw_bool(w, "enabled", c->syst.enable);
    jsonw_int(w, "changed", s->syst.n_changed);
    jsonw_int(w, "flagged", s->syst.n_flagged);
    jsonw_num(w, "max_range_m", s->syst.max_drange_m);
    jsonw_num(w, "max_azimuth_mrad", s->syst.max_daz_rad * 1e3);
    jsonw_num(w, "max_elevation_mrad", s->syst.max_del_rad * 1e3);
    jsonw_end(w);
    jsonw_object(w, "timetag");
    jsonw_bool(w, "enabled", c->time.enable);
    jsonw_num(w, "shift_s", s->time.shift_s);
    jsonw_int(w, "changed", s->time.n_changed);
    jsonw_end(w);
    jsonw_object(w, "refraction");
    jsonw_bool(w, "enabled", c->refr.enable);
    jsonw_str(w, "model", c->refr.model == SC_PREP_REFR_RAY ? "ray" : "formula");
    jsonw_bool(w, "ionosphere", c->refr.iono);
    jsonw_num(w, "n0_units", s->refr.n0_units);
    jsonw_int(w, "changed", s->refr.n_changed);
    jsonw_int(w, "out_of_range", s->refr.n_out_of_range);
    jsonw_num(w, "max_elevation_mrad", s->refr.max_del_rad * 1e3);
    jsonw_num(w, "max_range_m", s->refr.max_drange_m);
    jsonw_int(w, "met_records_used", s->refr.n_met_used);
    jsonw_num(w, "max_met_age_s", s->refr.max_met_age_s);
    jsonw_end(w);
    jsonw_object(w, "cutoff");
    jsonw_bool(w, "enabled", c->cutoff.enable);
    jsonw_num(w, "min_el_deg", c->cutoff.min_el_rad / SC_DEG_RAD);
    jsonw_int(w, "cut", s->cutoff.n_cut);
    jsonw_num(w, "solve_min_el_deg", c->cutoff.solve_min_el_rad / SC_DEG_RAD);
    jsonw_int(w, "solve_cut", s->cutoff.n_solve_cut);
    jsonw_end(w);
}

void
pipeline_json_result(jsonw *w, const char *key, const sc_pass_result *r,
                     const sc_pass_config *c)
{
    jsonw_object(w, key);
    jsonw_bool(w, "enabled", 1);
    jsonw_int(w, "rounds", r->prep_rounds);
    jsonw_num(w, "last_el_bias_mrad", r->prep_el_bias_rad * 1e3);
    jsonw_num(w, "last_range_bias_m", r->prep_range_bias_m);
    jsonw_int(w, "n_in", r->prep.n_in);
    jsonw_int(w, "n_usable", r->prep.n_usable);
    json_steps_1_3(w, &r->prep, &c->prep);
    json_steps_4_7(w, &r->prep, &c->prep);
    jsonw_end(w);
}

void
pipeline_print_npoints(FILE *f, const sc_pass_result *r, const sc_pass_config *c,
                       long samples)
{
    fprintf(f, "  normal points: %d of %.3g s from %ld samples (%d / %d per full bin, range "
            "/ angles; short bins %d/%d, unfit %d/%d)\n", r->n_np, c->npoint_bin_s, samples,
            r->np_nominal[0], r->np_nominal[1], r->np.n_short[0], r->np.n_short[1],
            r->np.n_unfit[0], r->np.n_unfit[1]);
}

void
pipeline_json_npoints(jsonw *w, const sc_pass_result *r, const sc_pass_config *c,
                      long samples)
{
    jsonw_object(w, "normal_points");
    jsonw_bool(w, "enabled", r->n_np > 0);
    if (r->n_np > 0) {
        jsonw_num(w, "bin_s", c->npoint_bin_s);
        jsonw_int(w, "samples", samples);
        jsonw_int(w, "points", r->n_np);
        jsonw_int(w, "per_bin_range", r->np_nominal[0]);
        jsonw_int(w, "per_bin_angles", r->np_nominal[1]);
        jsonw_int(w, "short_bins_range", r->np.n_short[0]);
        jsonw_int(w, "short_bins_angles", r->np.n_short[1]);
        jsonw_int(w, "unfit_bins_range", r->np.n_unfit[0]);
        jsonw_int(w, "unfit_bins_angles", r->np.n_unfit[1]);
    }
    jsonw_end(w);
}
