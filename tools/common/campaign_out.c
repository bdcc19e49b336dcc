/* campaign_out.c - see campaign_out.h */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign_out.h"
#include "jsonw.h"
#include "models.h"
#include "report.h"
#include "selfcal/estimate.h"
#include "selfcal/selfcal.h"

static const char *const link_text[3] = {"single pass", "kept", "untested"};

/* a result to show: converged, or its last iterate */
static int
solved(const campout *c)
{
    return c->status >= 0 || c->status == SC_ENOCONV;
}

static const char *
link_name(int l)
{
    return l >= 0 && l < 3 ? link_text[l] : "?";
}

void
campout_systematic(const campout *c, int r, sc_prep_pointing *m)
{
    const sc_camp_term *t = c->res->term[r];
    double tn, te, s;
    campin_known_model(c->in, r, m);
    m->az_zero_rad += t[SC_CT_IA].value;
    m->el_zero_rad += t[SC_CT_IE].value;
    m->collimation_rad += t[SC_CT_CA].value;
    m->nonorth_rad += t[SC_CT_NPAE].value;
    m->droop_rad += t[SC_CT_TF].value;
    /* the tilt as north and east components: TN = tilt cos At, TE = tilt sin At */
    tn = m->tilt_rad * cos(m->tilt_az_rad) + t[SC_CT_TN].value;
    te = m->tilt_rad * sin(m->tilt_az_rad) + t[SC_CT_TE].value;
    m->tilt_rad = hypot(tn, te);
    m->tilt_az_rad = m->tilt_rad > 0.0 ? atan2(te, tn) : 0.0;
    /* the preprocessing took R_true' = (R_m - off) / (1 + s); the campaign
     * found R_true' = (1 + RS) R_true + R0: together R_m = (1 + s)(1 + RS)
     * R_true + (1 + s) R0 + off */
    s = m->range_scale;
    m->range_offset_m += (1.0 + s) * t[SC_CT_R0].value;
    m->range_scale = (1.0 + s) * (1.0 + t[SC_CT_RS].value) - 1.0;
}

/* ---- text ------------------------------------------------------------ */

static void
summary_terms(FILE *f, const campout *c, int r)
{
    int k;
    for (k = 0; k < SC_CT_N; k++) {
        const sc_camp_term *t = &c->res->term[r][k];
        const char *unit;
        double u = sc_camp_term_unit_scale(k, &unit);
        if (t->status == SC_CAMP_NOT_WANTED && t->value == 0.0)
            continue;
        if (t->status == SC_CAMP_ESTIMATED)
            fprintf(f, "  %-5s %+14.6f %-4s +- %.6f (consider %.6f)  vif %.3g\n",
                    sc_camp_term_name(k), t->value * u, unit, t->sigma * u,
                    t->sigma_consider * u, t->vif);
        else
            fprintf(f, "  %-5s %+14.6f %-4s %s\n", sc_camp_term_name(k), t->value * u,
                    unit, sc_camp_status_text(t->status));
        if (t->status == SC_CAMP_HELD_SIGMA || t->status == SC_CAMP_HELD_VIF)
            fprintf(f, "        (gate: sigma %.4g %s against consider %.4g %s, vif %.3g)\n",
                    t->gate_sigma * u, unit, c->radars[r].consider_sigma[k] * u, unit, t->vif);
    }
}

static void
summary_links(FILE *f, const campout *c)
{
    const sc_camp_result *s = c->res;
    int i, j;
    fprintf(f, "clusters (link window %g revolutions, gate %s): %d; %d links tested, %d split, "
            "%d gate rounds\n", c->cfg->link_window_revs, c->cfg->gate ? "on" : "off",
            s->n_clusters, s->n_links_tested, s->n_links_split, s->gate_rounds);
    for (i = 0; i < s->n_clusters && s->cluster; i++) {
        const sc_camp_cluster *k = &s->cluster[i];
        fprintf(f, "  cluster %d: satellite %s, %d pass%s over %.2f rev%s: %s", i + 1,
                c->in->target[k->target], k->n_pass, k->n_pass == 1 ? "" : "es", k->revs,
                k->nx == 7 ? (k->extra == SC_CAMP_EXTRA_DRAG ? ", drag B estimated"
                                                      : ", along-track acceleration estimated")
                   : "", link_name(k->link));
        if (k->link == SC_CAMP_LINK_KEPT)
            fprintf(f, " (chi2 %.3g <= %.3g, %d dof)", k->link_chi2, k->link_limit,
                    k->link_dof);
        if (k->from_split)
            fprintf(f, "; split from a cluster that failed the gate (chi2 %.3g > %.3g)",
                    k->split_chi2, k->split_limit);
        fputs("; passes", f);
        for (j = 0; j < k->n_pass && s->order; j++)
            fprintf(f, " %d", s->order[k->first + j] + 1);
        fputc('\n', f);
    }
}

static void
summary_passes(FILE *f, const campout *c)
{
    const campin *in = c->in;
    int j;
    fputs("passes (residual rms range m, azimuth mrad, elevation mrad; used; edited):\n", f);
    for (j = 0; j < in->n_cp && c->res->pass; j++) {
        const campin_pass *p = &in->pass[in->cp_pass[j]];
        const sc_camp_pass_stat *ps = &c->res->pass[j];
        fprintf(f, "  %2d %s pass %d, radar %s, cluster %d: %.4f %.6f %.6f; %d/%d/%d; "
                "%d/%d/%d; max el %.1f deg\n", j + 1, in->file[p->file].path, p->arc + 1,
                in->radar[in->file[p->file].radar_ix].name, ps->cluster + 1, ps->rms[0],
                ps->rms[1] * 1e3, ps->rms[2] * 1e3, ps->n_used[0], ps->n_used[1],
                ps->n_used[2], ps->n_edited[0], ps->n_edited[1], ps->n_edited[2],
                ps->max_el_rad / SC_DEG_RAD);
    }
}

void
campout_summary(FILE *f, const campout *c)
{
    const sc_camp_result *s = c->res;
    const campin *in = c->in;
    int r;
    fprintf(f, "campaign: %d pass%s used of %d cut (%d too short or too low, %d failed the "
            "pass solve), %d satellite%s, %d radar%s; %s after %d iterations (%s)\n", in->n_cp,
            in->n_cp == 1 ? "" : "es", in->n_passes, in->n_skipped, in->n_failed,
            in->n_targets, in->n_targets == 1 ? "" : "s", in->n_radars,
            in->n_radars == 1 ? "" : "s",
            s->converged ? "converged" : "NOT converged", s->iterations,
            s->why && s->why[0] ? s->why : sc_strerror(c->status));
    fprintf(f, "  variance factor %.4g, chi2 %.6g over %ld rows, rcond global %.2e, cluster "
            "min %.2e; terms held by the observability gate: %d\n", s->sigma0_sq, s->chi2,
            s->n_rows, s->rcond_global, s->rcond_cluster_min, s->n_held);
    if (!solved(c)) {
        fprintf(f, "  no estimate: the campaign solve failed (%s)\n",
                s->why && s->why[0] ? s->why : sc_strerror(c->status));
        return;
    }
    for (r = 0; r < in->n_radars; r++) {
        fprintf(f, "radar %s (%.6f, %.6f, %.1f m)%s, %d pass%s (measured = true + term):\n",
                in->radar[r].name, in->radar[r].geo[0], in->radar[r].geo[1],
                in->radar[r].geo[2], in->radar[r].ref ? ", reference" : "",
                in->radar[r].n_passes, in->radar[r].n_passes == 1 ? "" : "es");
        summary_terms(f, c, r);
    }
    summary_links(f, c);
    summary_passes(f, c);
}

/* ---- JSON ------------------------------------------------------------ */

static void
json_term(jsonw *w, const campout *c, int r, int k)
{
    const sc_camp_term *t = &c->res->term[r][k];
    const char *unit;
    double u = sc_camp_term_unit_scale(k, &unit);
    int j;
    jsonw_object(w, NULL);
    jsonw_str(w, "name", sc_camp_term_name(k));
    jsonw_str(w, "unit", unit);
    jsonw_num(w, "value", t->value * u);
    jsonw_num(w, "sigma", t->sigma * u);
    jsonw_num(w, "sigma_consider", t->sigma_consider * u);
    jsonw_num(w, "sigma_alone", t->sigma_alone * u);
    jsonw_num(w, "vif", t->vif);
    jsonw_num(w, "gate_sigma", t->gate_sigma * u);
    jsonw_num(w, "consider_sigma_assumed", c->radars[r].consider_sigma[k] * u);
    jsonw_num(w, "prior_sigma", c->radars[r].prior_sigma[k] * u);
    jsonw_bool(w, "estimated", t->status == SC_CAMP_ESTIMATED);
    jsonw_int(w, "status_code", t->status);
    jsonw_str(w, "status", sc_camp_status_text(t->status));
    jsonw_int(w, "index", t->index);
    if (t->status != SC_CAMP_ESTIMATED) {
        /* what leaving it out can cost: each term's shift per consider sigma */
        jsonw_object(w, "shift_per_consider_sigma");
        for (j = 0; j < SC_CT_N; j++) {
            const char *uj;
            double sj = sc_camp_term_unit_scale(j, &uj);
            jsonw_num(w, sc_camp_term_name(j), t->shift_per_consider[j] * sj);
        }
        jsonw_end(w);
    }
    jsonw_end(w);
}

static void
json_model_ini(jsonw *w, const char *key, const sc_prep_pointing *m)
{
    jsonw_object(w, key);
    jsonw_num(w, "az_zero_mrad", m->az_zero_rad * 1e3);
    jsonw_num(w, "el_zero_mrad", m->el_zero_rad * 1e3);
    jsonw_num(w, "collimation_mrad", m->collimation_rad * 1e3);
    jsonw_num(w, "nonorth_mrad", m->nonorth_rad * 1e3);
    jsonw_num(w, "droop_mrad", m->droop_rad * 1e3);
    jsonw_num(w, "tilt_mrad", m->tilt_rad * 1e3);
    jsonw_num(w, "tilt_az_deg", m->tilt_az_rad / SC_DEG_RAD);
    jsonw_num(w, "range_scale_ppm", m->range_scale * 1e6);
    jsonw_num(w, "range_offset_m", m->range_offset_m);
    jsonw_end(w);
}

static void
json_radars(jsonw *w, const campout *c)
{
    const campin *in = c->in;
    int r, k;
    jsonw_array(w, "radars");
    for (r = 0; r < in->n_radars; r++) {
        sc_prep_pointing known, out;
        campin_known_model(in, r, &known);
        campout_systematic(c, r, &out);
        jsonw_object(w, NULL);
        jsonw_str(w, "name", in->radar[r].name);
        jsonw_nums(w, "site_lat_lon_deg_h_m", in->radar[r].geo, 3);
        jsonw_bool(w, "reference", in->radar[r].ref);
        jsonw_int(w, "n_passes", in->radar[r].n_passes);
        jsonw_array(w, "terms");
        for (k = 0; solved(c) && k < SC_CT_N; k++)
            json_term(w, c, r, k);
        jsonw_end(w);
        json_model_ini(w, "known_model", &known);
        if (solved(c))
            json_model_ini(w, "systematic", &out);
        jsonw_end(w);
    }
    jsonw_end(w);
}

static void
json_globals(jsonw *w, const campout *c)
{
    const sc_camp_result *s = c->res;
    int i, j;
    double row[SC_CAMP_NG_MAX];
    int ng = solved(c) ? s->ng : 0;
    jsonw_array(w, "globals");
    for (i = 0; i < ng; i++) {
        char nm[CAMPIN_NAME_MAX + 16];
        snprintf(nm, sizeof nm, "%s.%s", c->in->radar[s->g_radar[i]].name,
                 sc_camp_term_name(s->g_term[i]));
        jsonw_str(w, NULL, nm);
    }
    jsonw_end(w);
    jsonw_array(w, "correlation");
    for (i = 0; i < ng; i++) {
        for (j = 0; j < ng; j++)
            row[j] = s->corr[i][j];
        jsonw_nums(w, NULL, row, ng);
    }
    jsonw_end(w);
}

/* a 6-state's sigmas through x' = J x (J 6x6) */
static void
state_sigma(const double cov[SC_CAMP_NX_MAX][SC_CAMP_NX_MAX], const double j6[6][6],
            double sig[6])
{
    int i, a, b;
    for (i = 0; i < 6; i++) {
        double v = 0.0;
        for (a = 0; a < 6; a++)
            for (b = 0; b < 6; b++)
                v += j6[i][a] * cov[a][b] * j6[i][b];
        sig[i] = v > 0.0 ? sqrt(v) : 0.0;
    }
}

static void
json_state(jsonw *w, const char *key, const double x[6], const double sig[6])
{
    jsonw_object(w, key);
    jsonw_nums(w, "r_m", x, 3);
    jsonw_nums(w, "v_m_s", x + 3, 3);
    jsonw_nums(w, "sigma_r_m", sig, 3);
    jsonw_nums(w, "sigma_v_m_s", sig + 3, 3);
    jsonw_end(w);
}

/* the cluster's states: GCRS = C(T0)' x, ITRS r = x, v = M v + Mdot r
 * (frames.h: the instant frame is ITRS at T0 frozen), sigmas by the same
 * Jacobians; the frame is rebuilt at the cluster's epoch */
static void
json_cluster_states(jsonw *w, const campout *c, const sc_camp_cluster *k)
{
    static sc_iframe fr;
    double jg[6][6], ji[6][6], m[3][3], md[3][3], sg[6], si[6];
    int a, b;
    memset(jg, 0, sizeof jg);
    memset(ji, 0, sizeof ji);
    if (sc_iframe_init(&fr, c->cfg->lt, k->t0, c->in->o.m.dut1_s,
                       c->in->o.m.pole_arcsec[0] * SC_ARCSEC_RAD,
                       c->in->o.m.pole_arcsec[1] * SC_ARCSEC_RAD,
                       (sc_iframe_model)c->cfg->frame_model, -60.0, 60.0) < 0 ||
        sc_iframe_to_itrs(&fr, 0.0, m, md) < 0) {
        json_state(w, "gcrs", k->x_gcrs, k->sigma);
        json_state(w, "itrs", k->x_itrs, k->sigma);
        return;
    }
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++) {
            jg[a][b] = jg[a + 3][b + 3] = fr.c0[b][a];
            ji[a][b] = ji[a + 3][b + 3] = m[a][b];
            ji[a + 3][b] = md[a][b];
        }
    state_sigma((const double (*)[SC_CAMP_NX_MAX])k->cov, (const double (*)[6])jg, sg);
    state_sigma((const double (*)[SC_CAMP_NX_MAX])k->cov, (const double (*)[6])ji, si);
    json_state(w, "gcrs", k->x_gcrs, sg);
    json_state(w, "itrs", k->x_itrs, si);
}

static void
json_clusters(jsonw *w, const campout *c)
{
    const sc_camp_result *s = c->res;
    int i, j;
    jsonw_array(w, "clusters");
    for (i = 0; i < s->n_clusters && s->cluster; i++) {
        const sc_camp_cluster *k = &s->cluster[i];
        char t0[64];
        jsonw_object(w, NULL);
        jsonw_int(w, "index", i + 1);
        jsonw_str(w, "satellite", c->in->target[k->target]);
        obsfile_format_utc(c->cfg->lt, k->t0, t0, sizeof t0);
        jsonw_str(w, "t0_utc", t0);
        jsonw_num(w, "span_s", k->span_s);
        jsonw_num(w, "revolutions", k->revs);
        jsonw_int(w, "nx", k->nx);
        jsonw_array(w, "passes");
        for (j = 0; j < k->n_pass && s->order; j++)
            jsonw_int(w, NULL, s->order[k->first + j] + 1);
        jsonw_end(w);
        jsonw_object(w, "inertial");
        jsonw_nums(w, "x", k->x, k->nx);
        jsonw_nums(w, "sigma", k->sigma, k->nx);
        jsonw_end(w);
        if (k->nx == 7 && k->extra == SC_CAMP_EXTRA_ALONG) {
            jsonw_num(w, "along_track_m_s2", k->x[6]);
            jsonw_num(w, "along_track_sigma_m_s2", k->sigma[6]);
        } else if (k->nx == 7) {
            jsonw_num(w, "drag_b_m2_kg", k->x[6]);
            jsonw_num(w, "drag_b_sigma_m2_kg", k->sigma[6]);
        }
        if (solved(c))
            json_cluster_states(w, c, k);
        jsonw_object(w, "link");
        jsonw_str(w, "decision", link_name(k->link));
        jsonw_num(w, "chi2", k->link_chi2);
        jsonw_num(w, "limit", k->link_limit);
        jsonw_int(w, "dof", k->link_dof);
        jsonw_bool(w, "from_split", k->from_split);
        jsonw_num(w, "split_chi2", k->split_chi2);
        jsonw_num(w, "split_limit", k->split_limit);
        jsonw_end(w);
        jsonw_int(w, "epoch_pass", k->ref_pass + 1);
        jsonw_end(w);
    }
    jsonw_end(w);
}

static void
json_one_pass(jsonw *w, const campout *c, int i)
{
    const campin *in = c->in;
    const campin_pass *p = &in->pass[i];
    const campin_file *f = &in->file[p->file];
    char ts[64];
    jsonw_object(w, NULL);
    jsonw_str(w, "source", f->path);
    jsonw_int(w, "arc", p->arc + 1);
    jsonw_str(w, "radar", in->radar[f->radar_ix].name);
    jsonw_str(w, "satellite", in->target[f->target_ix]);
    obsfile_format_utc(in->use_lt ? &in->lt : NULL, p->span.t_start, ts, sizeof ts);
    jsonw_str(w, "t_start_utc", ts);
    obsfile_format_utc(in->use_lt ? &in->lt : NULL, p->span.t_end, ts, sizeof ts);
    jsonw_str(w, "t_end_utc", ts);
    jsonw_num(w, "duration_s", p->span.duration_s);
    jsonw_int(w, "n_obs", p->span.n);
    jsonw_num(w, "max_elevation_deg", p->span.max_el_rad / SC_DEG_RAD);
    jsonw_bool(w, "used", p->used);
    jsonw_str(w, "left_out_because", p->why);
    jsonw_int(w, "campaign_index", p->used ? p->cp + 1 : 0);
    if (p->rounds > 0) {
        jsonw_object(w, "single_pass");
        jsonw_str(w, "status", sc_strerror(p->status));
        jsonw_int(w, "rounds", p->rounds);
        jsonw_int(w, "n_points", p->n);
        jsonw_bool(w, "normal_points", p->n_np > 0);
        report_json_rae(w, "bias", p->bias, 0);
        report_json_rae(w, "sigma", p->bias_sigma, 0);
        jsonw_end(w);
    }
    if (p->used && c->res->pass && solved(c)) {
        const sc_camp_pass_stat *ps = &c->res->pass[p->cp];
        jsonw_int(w, "cluster", ps->cluster + 1);
        report_json_rae(w, "rms", ps->rms, 0);
        report_json_rae(w, "mean_residual", ps->mean, 0);
        report_json_counts(w, "n_used", ps->n_used);
        report_json_counts(w, "n_edited", ps->n_edited);
        jsonw_num(w, "chi2", ps->chi2);
        jsonw_num(w, "chi2_alone", ps->chi2_alone);
    }
    jsonw_end(w);
}

void
campout_json(FILE *f, const campout *c)
{
    const sc_camp_result *s = c->res;
    const campin *in = c->in;
    jsonw w;
    int i;
    jsonw_init(&w, f);
    jsonw_object(&w, NULL);
    report_json_head(&w, "campaign");
    jsonw_str(&w, "tool", c->tool);
    jsonw_int(&w, "exit_code", c->exit_code);
    jsonw_str(&w, "status", sc_strerror(c->status));
    jsonw_str(&w, "reason", s->why ? s->why : "");
    jsonw_bool(&w, "solved", solved(c));
    jsonw_bool(&w, "converged", s->converged);
    jsonw_int(&w, "iterations", s->iterations);
    jsonw_num(&w, "chi2", s->chi2);
    jsonw_num(&w, "variance_factor", s->sigma0_sq);
    jsonw_int(&w, "n_rows", s->n_rows);
    jsonw_num(&w, "rcond_global", s->rcond_global);
    jsonw_num(&w, "rcond_cluster_min", s->rcond_cluster_min);
    jsonw_int(&w, "n_passes_cut", in->n_passes);
    jsonw_int(&w, "n_passes_used", in->n_cp);
    jsonw_int(&w, "n_passes_too_short", in->n_skipped);
    jsonw_int(&w, "n_passes_failed", in->n_failed);
    jsonw_int(&w, "n_clusters", s->n_clusters);
    jsonw_int(&w, "n_links_tested", s->n_links_tested);
    jsonw_int(&w, "n_links_split", s->n_links_split);
    jsonw_int(&w, "gate_rounds", s->gate_rounds);
    jsonw_int(&w, "n_held", s->n_held);
    jsonw_array(&w, "satellites");
    for (i = 0; i < in->n_targets; i++)
        jsonw_str(&w, NULL, in->target[i]);
    jsonw_end(&w);
    json_radars(&w, c);
    json_globals(&w, c);
    json_clusters(&w, c);
    jsonw_array(&w, "passes");
    for (i = 0; i < in->n_passes; i++)
        json_one_pass(&w, c, i);
    jsonw_end(&w);
    jsonw_object(&w, "model");
    jsonw_str(&w, "text", c->model_text ? c->model_text : "");
    jsonw_str(&w, "gravity", models_gravity_names[in->o.m.gravity]);
    jsonw_bool(&w, "sun_moon", in->o.m.sun_moon && in->o.m.gravity != MODELS_TWO_BODY);
    jsonw_bool(&w, "light_time", in->o.m.light_time);
    jsonw_str(&w, "time_tag", models_tag_names[in->o.m.tag]);
    jsonw_str(&w, "frame_model", models_frame_names[in->o.m.frame_model]);
    jsonw_num(&w, "drag_b_m2_kg", in->o.m.drag_b);
    jsonw_num(&w, "link_window_revs", c->cfg->link_window_revs);
    jsonw_bool(&w, "link_gate", c->cfg->gate);
    jsonw_num(&w, "gate_alpha", c->cfg->gate_alpha);
    jsonw_num(&w, "drag_after_revs", c->cfg->drag_after_revs);
    jsonw_bool(&w, "preprocessing", in->o.pp.prep);
    jsonw_nums(&w, "sigma_weights_m_mrad_mrad", in->o.m.sigma, 3);
    jsonw_end(&w);
    jsonw_end(&w);
    fputc('\n', f);
}

/* ---- the [systematic] section ---------------------------------------- */

int
campout_ini(FILE *f, const campout *c, int r)
{
    const sc_camp_term *t = c->res->term[r];
    sc_prep_pointing m;
    int k;
    campout_systematic(c, r, &m);
    fprintf(f, "# the pointing model of radar %s estimated by %s from %d passes\n"
            "# (the known model its preprocessing removed plus the campaign's terms),\n"
            "# to be applied as known corrections: selfcal-replay --config FILE, or\n"
            "# this section in place of [systematic] of the radar's configuration.\n",
            c->in->radar[r].name, c->tool, c->in->radar[r].n_passes);
    for (k = 0; k < SC_CT_N; k++) {
        const char *unit;
        double u = sc_camp_term_unit_scale(k, &unit);
        fprintf(f, "#   %-5s %+.6f %s (%s)\n", sc_camp_term_name(k), t[k].value * u, unit,
                t[k].status == SC_CAMP_ESTIMATED ? "estimated" : sc_camp_status_text(t[k].status));
    }
    if (t[SC_CT_ACEC].value != 0.0 || t[SC_CT_ACES].value != 0.0 || t[SC_CT_KR].value != 0.0
        || t[SC_CT_DT].value != 0.0)
        fputs("# ACEC, ACES (encoder eccentricity), KR (refraction scale) and DT (time\n"
              "# tag: [timetag] latency_s) have no [systematic] key: not written below\n", f);
    fputs("[systematic]\nenable = yes\n", f);
    fprintf(f, "az_zero_mrad = %.17g\n", m.az_zero_rad * 1e3);
    fprintf(f, "el_zero_mrad = %.17g\n", m.el_zero_rad * 1e3);
    fprintf(f, "collimation_mrad = %.17g\n", m.collimation_rad * 1e3);
    fprintf(f, "nonorth_mrad = %.17g\n", m.nonorth_rad * 1e3);
    fprintf(f, "droop_mrad = %.17g\n", m.droop_rad * 1e3);
    fprintf(f, "tilt_mrad = %.17g\n", m.tilt_rad * 1e3);
    fprintf(f, "tilt_az_deg = %.17g\n", m.tilt_az_rad / SC_DEG_RAD);
    fprintf(f, "range_scale_ppm = %.17g\n", m.range_scale * 1e6);
    fprintf(f, "range_offset_m = %.17g\n", m.range_offset_m);
    if (c->in->o.pp.prep)
        fprintf(f, "max_el_deg = %.17g\n", c->in->radar[r].pc.prep.syst.max_el_rad / SC_DEG_RAD);
    return ferror(f) ? -1 : 0;
}

/* ---- HTML ------------------------------------------------------------ */

static void
esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
    }
}

static const char *const pass_colour[8] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                           "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

/* one term: its value with the 1- and 3-sigma bars (formal) and the
 * consider sigma's 1-sigma band, and zero */
static void
svg_term(FILE *f, const campout *c, int r, int k)
{
    const sc_camp_term *t = &c->res->term[r][k];
    const char *unit;
    double u = sc_camp_term_unit_scale(k, &unit), b = t->value * u, sg = t->sigma * u;
    double sc = t->sigma_consider * u, half = 4.0 * (sc > sg ? sc : sg), lo, hi, x0, x1;
    if (!(half > 0.0))
        half = fabs(b) > 0.0 ? fabs(b) : 1.0;
    lo = b - half;
    hi = b + half;
    if (lo > 0.0 && lo < half)
        lo = -0.2 * half;
    if (hi < 0.0 && -hi < half)
        hi = 0.2 * half;
#define PX(v) (20.0 + ((v) - lo) / (hi - lo) * 520.0)
    fprintf(f, "<svg class=\"plot\" width=\"560\" height=\"70\" viewBox=\"0 0 560 70\" "
            "xmlns=\"http://www.w3.org/2000/svg\"><text x=\"20\" y=\"14\" class=\"title\">"
            "%s = %+.6g %s, 1&#963; %.3g (consider %.3g) %s</text>\n", sc_camp_term_name(k), b,
            unit, sg, sc, unit);
    fprintf(f, "<line x1=\"20\" x2=\"540\" y1=\"50\" y2=\"50\" class=\"grid\"/>"
            "<text x=\"20\" y=\"64\" class=\"xt\">%.4g</text><text x=\"540\" y=\"64\" "
            "class=\"xt\">%.4g</text>\n", lo, hi);
    if (sc > 0.0) {
        x0 = PX(b - sc);
        x1 = PX(b + sc);
        fprintf(f, "<rect x=\"%.1f\" y=\"28\" width=\"%.1f\" height=\"16\" class=\"cons\"/>\n",
                x0, x1 - x0);
    }
    if (sg > 0.0) {
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"36\" y2=\"36\" class=\"bar3\"/>\n",
                PX(b - 3 * sg), PX(b + 3 * sg));
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"36\" y2=\"36\" class=\"bar1\"/>\n",
                PX(b - sg), PX(b + sg));
    }
    fprintf(f, "<circle cx=\"%.1f\" cy=\"36\" r=\"4\" class=\"est\"/>\n", PX(b));
    if (0.0 >= lo && 0.0 <= hi)
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"24\" y2=\"54\" class=\"zero\"/>\n",
                PX(0.0), PX(0.0));
#undef PX
    fputs("</svg>\n", f);
}

/* the passes used on the sky: azimuth clockwise from north, elevation
 * inward, one colour per pass */
static void
svg_sky(FILE *f, const campout *c)
{
    const double cx = 170, cy = 165, R = 135;
    const campin *in = c->in;
    int j, i, k;
    fputs("<svg class=\"plot\" width=\"340\" height=\"330\" viewBox=\"0 0 340 330\" "
          "xmlns=\"http://www.w3.org/2000/svg\"><text x=\"8\" y=\"16\" class=\"title\">"
          "passes used on the sky (azimuth from north, clockwise)</text>\n", f);
    for (k = 0; k < 3; k++)
        fprintf(f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"%.1f\" class=\"ring\"/>\n", cx, cy,
                R * (3 - k) / 3.0);
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" class=\"card\">N</text><text x=\"%.0f\" y=\"%.0f\" "
            "class=\"card\">E</text>\n", cx, cy - R - 4, cx + R + 8, cy + 4);
    for (j = 0; j < in->n_cp; j++) {
        const campin_pass *p = &in->pass[in->cp_pass[j]];
        int thin = p->n > 400 ? p->n / 400 + 1 : 1;
        fprintf(f, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" d=\"",
                pass_colour[j % 8]);
        for (i = 0, k = 0; i < p->n; i += thin) {
            const sc_obs *o = &p->obs[i];
            double rr = (90.0 - o->el_rad / SC_DEG_RAD) / 90.0 * R;
            if (o->flags & SC_OBS_NO_ANGLES)
                continue;
            rr = rr < 0 ? 0 : rr;
            fprintf(f, "%c%.1f %.1f", k++ ? 'L' : 'M', cx + rr * sin(o->az_rad),
                    cy - rr * cos(o->az_rad));
        }
        fputs("\"/>\n", f);
    }
    fputs("</svg>\n", f);
}

/* per pass: the residual rms and mean of one component against the
 * pass's highest elevation (ax 0) or its azimuth there (ax 1) */
static void
svg_pass_resid(FILE *f, const campout *c, int comp, int ax)
{
    static const char *const cname[3] = {"range (m)", "azimuth (mrad)", "elevation (mrad)"};
    const campin *in = c->in;
    double ymax = 0.0, u = comp ? 1e3 : 1.0, x, y;
    int j;
    for (j = 0; j < in->n_cp; j++) {
        const sc_camp_pass_stat *ps = &c->res->pass[j];
        double a = (fabs(ps->mean[comp]) + ps->rms[comp]) * u;
        ymax = a > ymax ? a : ymax;
    }
    ymax = ymax > 0.0 ? 1.1 * ymax : 1.0;
    fprintf(f, "<svg class=\"plot\" width=\"360\" height=\"200\" viewBox=\"0 0 360 200\" "
            "xmlns=\"http://www.w3.org/2000/svg\"><text x=\"8\" y=\"14\" class=\"title\">"
            "%s: mean &#177; rms per pass</text>\n", cname[comp]);
    fprintf(f, "<rect x=\"50\" y=\"24\" width=\"290\" height=\"140\" class=\"area\"/>"
            "<line x1=\"50\" x2=\"340\" y1=\"94\" y2=\"94\" class=\"zero\"/>"
            "<text x=\"46\" y=\"28\" class=\"yt\">%.3g</text><text x=\"46\" y=\"168\" "
            "class=\"yt\">%.3g</text><text x=\"195\" y=\"190\" class=\"xl\">%s</text>\n", ymax,
            -ymax, ax ? "azimuth at the highest point (deg)" : "highest elevation (deg)");
    for (j = 0; j < in->n_cp; j++) {
        const campin_pass *p = &in->pass[in->cp_pass[j]];
        const sc_camp_pass_stat *ps = &c->res->pass[j];
        double az = 0.0, el = -1.0;
        int i;
        for (i = 0; i < p->n; i++)
            if (!(p->obs[i].flags & SC_OBS_NO_ANGLES) && p->obs[i].el_rad > el) {
                el = p->obs[i].el_rad;
                az = sc_wrap_2pi(p->obs[i].az_rad);
            }
        x = 50.0 + (ax ? az / (2 * SC_PI) : ps->max_el_rad / (0.5 * SC_PI)) * 290.0;
        y = 94.0 - ps->mean[comp] * u / ymax * 70.0;
        fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                "stroke-width=\"3\"/><circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"%s\"/>\n",
                x, x, y - ps->rms[comp] * u / ymax * 70.0, y + ps->rms[comp] * u / ymax * 70.0,
                pass_colour[j % 8], x, y, pass_colour[j % 8]);
    }
    fputs("</svg>\n", f);
}

/* every used point's residual of one component against its elevation
 * (ax 0) or azimuth (ax 1), one colour per pass, the y range four times
 * the largest pass rms (beyond it drawn on the edge) */
static void
svg_point_resid(FILE *f, const campout *c, int comp, int ax)
{
    static const char *const cname[3] = {"range (m)", "azimuth (mrad)", "elevation (mrad)"};
    const campin *in = c->in;
    double ymax = 0.0, u = comp ? 1e3 : 1.0;
    int j, i;
    for (j = 0; j < in->n_cp; j++)
        ymax = fmax(ymax, 4.0 * c->res->pass[j].rms[comp] * u);
    ymax = ymax > 0.0 ? ymax : 1.0;
    fprintf(f, "<svg class=\"plot\" width=\"380\" height=\"210\" viewBox=\"0 0 380 210\" "
            "xmlns=\"http://www.w3.org/2000/svg\"><text x=\"8\" y=\"14\" class=\"title\">"
            "%s residual against %s</text>\n", cname[comp], ax ? "azimuth" : "elevation");
    fprintf(f, "<rect x=\"60\" y=\"24\" width=\"300\" height=\"150\" class=\"area\"/>"
            "<line x1=\"60\" x2=\"360\" y1=\"99\" y2=\"99\" class=\"zero\"/>"
            "<text x=\"56\" y=\"28\" class=\"yt\">%.3g</text><text x=\"56\" y=\"103\" "
            "class=\"yt\">0</text><text x=\"56\" y=\"178\" class=\"yt\">%.3g</text>"
            "<text x=\"60\" y=\"188\" class=\"xt\">0</text><text x=\"360\" y=\"188\" "
            "class=\"xt\">%d</text><text x=\"210\" y=\"202\" class=\"xl\">%s (deg)</text>\n",
            ymax, -ymax, ax ? 360 : 90, ax ? "azimuth" : "elevation");
    for (j = 0; j < in->n_cp; j++) {
        const sc_camp_pass *q = &in->cp[j];
        int thin = q->n > 600 ? q->n / 600 + 1 : 1;
        fprintf(f, "<path stroke=\"%s\" stroke-width=\"2\" stroke-linecap=\"round\" d=\"",
                pass_colour[j % 8]);
        for (i = 0; i < q->n; i += thin) {
            const sc_obs *o = &q->obs[i];
            double r = c->resid[j][i][comp] * u, x, y;
            if (!isfinite(r) || (o->flags & (comp ? SC_OBS_NO_ANGLES : SC_OBS_NO_RANGE)))
                continue;
            x = 60.0 + (ax ? sc_wrap_2pi(o->az_rad) / (2 * SC_PI)
                           : fmax(o->el_rad, 0.0) / (0.5 * SC_PI)) * 300.0;
            y = 99.0 - fmax(-1.0, fmin(1.0, r / ymax)) * 75.0;
            fprintf(f, "M%.1f %.1fh0", x, y);
        }
        fputs("\"/>\n", f);
    }
    fputs("</svg>\n", f);
}

static void
svg_corr(FILE *f, const campout *c)
{
    const sc_camp_result *s = c->res;
    int i, j, n = s->ng, cell = n > 20 ? 14 : 24;
    if (n < 2)
        return;
    fprintf(f, "<svg class=\"plot\" width=\"%d\" height=\"%d\" xmlns=\"http://www.w3.org/2000/"
            "svg\">\n", 90 + n * cell, 30 + n * cell);
    for (i = 0; i < n; i++) {
        fprintf(f, "<text x=\"84\" y=\"%d\" class=\"yt\">%s.%s</text>\n", 30 + i * cell + cell / 2 + 4,
                c->in->radar[s->g_radar[i]].name, sc_camp_term_name(s->g_term[i]));
        for (j = 0; j < n; j++) {
            double v = s->corr[i][j];
            int red = v > 0 ? 255 : (int)(255 * (1 + v)), blue = v < 0 ? 255 : (int)(255 * (1 - v));
            int green = (int)(255 * (1 - fabs(v)));
            fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"rgb(%d,%d,%d)\">"
                    "<title>%.4f</title></rect>\n", 90 + j * cell, 30 + i * cell, cell, cell,
                    red, green, blue, v);
        }
    }
    fputs("</svg>\n", f);
}

static void
html_tables(FILE *f, const campout *c)
{
    const campin *in = c->in;
    const sc_camp_result *s = c->res;
    int i, j;
    fputs("<h2>Link decisions</h2>\n<table><tr><th>cluster</th><th>satellite</th><th>passes"
          "</th><th>revolutions</th><th>decision</th><th>chi2</th><th>limit</th><th>dof</th>"
          "</tr>\n", f);
    for (i = 0; i < s->n_clusters && s->cluster; i++) {
        const sc_camp_cluster *k = &s->cluster[i];
        fprintf(f, "<tr><td>%d</td><td>", i + 1);
        esc(f, in->target[k->target]);
        fputs("</td><td>", f);
        for (j = 0; j < k->n_pass && s->order; j++)
            fprintf(f, "%s%d", j ? ", " : "", s->order[k->first + j] + 1);
        fprintf(f, "</td><td>%.2f</td><td>%s%s</td><td>%.4g</td><td>%.4g</td><td>%d</td></tr>\n",
                k->revs, link_name(k->link), k->from_split ? " (split from a failed link)" : "",
                k->link_chi2, k->link_limit, k->link_dof);
    }
    fputs("</table>\n<h2>Passes</h2>\n<table><tr><th>#</th><th>file</th><th>radar</th><th>"
          "satellite</th><th>max el</th><th>points</th><th>rms R m</th><th>rms A mrad</th>"
          "<th>rms E mrad</th><th>cluster</th><th>note</th></tr>\n", f);
    for (i = 0; i < in->n_passes; i++) {
        const campin_pass *p = &in->pass[i];
        const campin_file *fl = &in->file[p->file];
        fprintf(f, "<tr><td>%d</td><td>", p->used ? p->cp + 1 : 0);
        esc(f, fl->path);
        fprintf(f, " pass %d</td><td>", p->arc + 1);
        esc(f, in->radar[fl->radar_ix].name);
        fputs("</td><td>", f);
        esc(f, in->target[fl->target_ix]);
        fprintf(f, "</td><td>%.1f</td><td>%d</td>", p->span.max_el_rad / SC_DEG_RAD, p->n);
        if (p->used && s->pass && solved(c)) {
            const sc_camp_pass_stat *ps = &s->pass[p->cp];
            fprintf(f, "<td>%.4f</td><td>%.5f</td><td>%.5f</td><td>%d</td><td></td></tr>\n",
                    ps->rms[0], ps->rms[1] * 1e3, ps->rms[2] * 1e3, ps->cluster + 1);
        } else if (p->used) {
            fputs("<td></td><td></td><td></td><td></td><td class=\"warn\">no estimate</td>"
                  "</tr>\n", f);
        } else {
            fputs("<td></td><td></td><td></td><td></td><td class=\"warn\">left out: ", f);
            esc(f, p->why);
            fputs("</td></tr>\n", f);
        }
    }
    fputs("</table>\n", f);
}

void
campout_html(FILE *f, const campout *c)
{
    const campin *in = c->in;
    const sc_camp_result *s = c->res;
    int r, k, comp;
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>selfcal "
          "campaign</title>\n<style>body{font-family:sans-serif;margin:1.5em;max-width:1200px}"
          "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:"
          "2px 6px}.plot{margin:4px}.area{fill:#fafafa;stroke:#999}.grid{stroke:#ddd}.zero"
          "{stroke:#555;stroke-dasharray:3 2}.ring{fill:none;stroke:#ccc}.title{font-size:12px}"
          ".xt,.yt,.xl,.card{font-size:10px}.yt{text-anchor:end}.xt,.xl{text-anchor:middle}"
          ".bar1{stroke:#1f77b4;stroke-width:6}.bar3{stroke:#1f77b4;stroke-width:2}.est{fill:"
          "#d62728}.cons{fill:#f0c36d;opacity:.5}.warn{color:#b00}</style></head><body>\n", f);
    fputs("<h1>Calibration campaign</h1>\n<p>", f);
    esc(f, c->tool);
    fprintf(f, ": %d passes used of %d (%d too short, %d failed the pass solve), %d clusters, "
            "%s after %d iterations (%s); variance factor %.4g; terms held by the "
            "observability gate: %d.</p>\n<p>", in->n_cp, in->n_passes, in->n_skipped,
            in->n_failed, s->n_clusters, s->converged ? "converged" : "NOT converged",
            s->iterations, sc_strerror(c->status), s->sigma0_sq, s->n_held);
    esc(f, c->model_text);
    fputs("</p>\n", f);
    if (!solved(c)) {
        fputs("<p class=\"warn\">No estimate: the campaign solve failed: ", f);
        esc(f, s->why && s->why[0] ? s->why : sc_strerror(c->status));
        fputs("</p>\n", f);
    }
    for (r = 0; solved(c) && r < in->n_radars; r++) {
        fputs("<h2>Radar ", f);
        esc(f, in->radar[r].name);
        fprintf(f, "%s</h2>\n<p>Terms (measured = true + term); thick bar 1&#963;, thin 3&#963;"
                " (formal), shaded: 1&#963; with the held terms considered.</p>\n",
                in->radar[r].ref ? " (reference)" : "");
        for (k = 0; k < SC_CT_N; k++) {
            const sc_camp_term *t = &s->term[r][k];
            if (t->status == SC_CAMP_ESTIMATED) {
                svg_term(f, c, r, k);
            } else if (t->status != SC_CAMP_NOT_WANTED) {
                fprintf(f, "<p class=\"warn\">%s held: ", sc_camp_term_name(k));
                esc(f, sc_camp_status_text(t->status));
                fputs("</p>\n", f);
            }
        }
    }
    fputs("<h2>Residuals per pass</h2>\n<p>At the solution, the radar's terms included; "
          "one colour per pass (the sky plot's).</p>\n<div>", f);
    for (comp = 0; comp < 3 && s->pass && solved(c); comp++) {
        if (c->resid) {
            svg_point_resid(f, c, comp, 0);
            svg_point_resid(f, c, comp, 1);
        }
    }
    fputs("</div>\n<p>Mean and rms of each pass.</p>\n<div>", f);
    for (comp = 0; comp < 3 && s->pass && solved(c); comp++) {
        svg_pass_resid(f, c, comp, 0);
        svg_pass_resid(f, c, comp, 1);
    }
    fputs("</div>\n<h2>Sky</h2>\n", f);
    svg_sky(f, c);
    fputs("<h2>Correlations of the estimated terms</h2>\n", f);
    if (solved(c))
        svg_corr(f, c);
    html_tables(f, c);
    fputs("</body></html>\n", f);
}

/* ---- residuals at the solution ---------------------------------------- */

/* one cluster's frame over its passes, at its epoch */
static int
cluster_frame(const campout *c, const sc_camp_cluster *k, double pad, sc_iframe *fr,
              double *lo, double *hi)
{
    const campin *in = c->in;
    int j;
    *lo = *hi = 0.0;
    for (j = 0; j < k->n_pass; j++) {
        const campin_pass *p = &in->pass[in->cp_pass[c->res->order[k->first + j]]];
        *lo = fmin(*lo, sc_time_diff(p->obs[0].t, k->t0));
        *hi = fmax(*hi, sc_time_diff(p->obs[p->n - 1].t, k->t0));
    }
    *lo -= 60.0 + pad;
    *hi += 60.0 + pad;
    return sc_iframe_init(fr, c->cfg->lt, k->t0, in->o.m.dut1_s,
                          in->o.m.pole_arcsec[0] * SC_ARCSEC_RAD,
                          in->o.m.pole_arcsec[1] * SC_ARCSEC_RAD,
                          (sc_iframe_model)c->cfg->frame_model, *lo, *hi);
}

/* the terms of the pass's radar taken off the residuals of the orbit */
static void
take_terms(const campout *c, const sc_camp_pass *q, const report_resid *rr, double (*out)[3])
{
    const sc_camp_term *t = c->res->term[q->radar];
    int j, i, k;
    for (j = 0; j < q->n; j++) {
        const sc_obs *o = &q->obs[j];
        double d[3][SC_CT_N], rtrue = o->range_m - rr[j].after[0];
        sc_camp_partials(o->az_rad, o->el_rad, isfinite(rtrue) ? rtrue : o->range_m, NULL,
                         q->refr ? q->refr[j] : NULL, d);
        for (i = 0; i < 3; i++) {
            double m = 0.0;
            for (k = 0; k < SC_CT_N; k++)
                if (k != SC_CT_DT)
                    m += d[i][k] * t[k].value;
            out[j][i] = rr[j].after[i] - m;
        }
        out[j][1] = sc_wrap_pi(out[j][1]);
    }
}

static int
cluster_residuals(campout *c, const sc_camp_config *cfg, const sc_camp_cluster *k,
                  sc_iframe *fr, sc_gravity_field *field)
{
    const campin_opts *o = &c->in->o;
    sc_force_model fm;
    sc_est_config ec;
    sc_est_result er;
    double lo, hi, dt_max = 0.0;
    int j, r, st;
    for (r = 0; r < c->in->n_radars; r++)
        dt_max = fmax(dt_max, fabs(c->res->term[r][SC_CT_DT].value));
    if ((st = cluster_frame(c, k, dt_max, fr, &lo, &hi)) < 0)
        return st;
    sc_est_defaults(&ec);
    if (cfg->force) {
        if ((st = models_force_setup(o->m.gravity, o->m.sun_moon, fr, field, &fm, lo, hi)) < 0)
            return st;
        fm.drag = cfg->force->drag;
        fm.drag_b_m2_kg = k->nx == 7 ? k->x[6] : cfg->force->drag_b_m2_kg;
        ec.force = &fm;
    }
    ec.prop = cfg->prop;
    ec.obs = cfg->obs;
    memset(&er, 0, sizeof er);
    memcpy(er.x0, k->x, sizeof er.x0);
    er.np = 10;
    for (j = 0; j < k->n_pass; j++) {
        int cp = c->res->order[k->first + j];
        const sc_camp_pass *q = &c->in->cp[cp];
        report_resid *rr = malloc((size_t)q->n * sizeof *rr);
        er.bias[3] = c->res->term[q->radar][SC_CT_DT].value;
        if (!rr || !(c->resid[cp] = malloc((size_t)q->n * sizeof *c->resid[cp]))) {
            free(rr);
            return SC_EFULL;
        }
        st = report_residuals(&ec, c->radars[q->radar].st, fr, q->obs, q->n, &er, NULL, rr);
        if (st < 0 && st != SC_ENODATA) {
            free(rr);
            return st;
        }
        take_terms(c, q, rr, c->resid[cp]);
        free(rr);
    }
    return SC_OK;
}

int
campout_residuals(campout *c, const sc_camp_config *cfg)
{
    static sc_iframe fr;
    static sc_gravity_field field;
    int k;
    c->resid = NULL;
    if (!solved(c) || !c->res->cluster || !c->res->order)
        return -1;
    if (!(c->resid = calloc((size_t)c->in->n_cp, sizeof *c->resid)))
        return -1;
    for (k = 0; k < c->res->n_clusters; k++)
        if (cluster_residuals(c, cfg, &c->res->cluster[k], &fr, &field) < 0) {
            campout_free_residuals(c);
            return -1;
        }
    return 0;
}

void
campout_free_residuals(campout *c)
{
    int j;
    for (j = 0; c->resid && j < c->in->n_cp; j++)
        free(c->resid[j]);
    free(c->resid);
    c->resid = NULL;
}
