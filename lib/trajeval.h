/*
 * trajeval.h - the trajectory's dense output as the observation model's
 * kernel needs it (library-internal, not installed): the bracket found
 * from a hint, and only the position rows of the STM.  Bit for bit the
 * values sc_traj_eval returns (the same Hermite weights and sums).
 */
#ifndef SELFCAL_LIB_TRAJEVAL_H
#define SELFCAL_LIB_TRAJEVAL_H

#include "selfcal/orbit.h"

/*
 * sc_traj_eval_hint - sc_traj_eval with a bracket hint, and the STM's
 * position rows only.
 * Given: tr, t_s; *hint a node index from an earlier call on the same
 *   trajectory (or -1): when node[*hint] .. node[*hint + 1] brackets t_s
 *   as the binary search would, no search is done.
 * Returned: x[6] (may be NULL); phi_r[3][6] (may be NULL, not both)
 *   rows 0..2 of Phi(t, T0); *hint the bracket used.
 * Status: as sc_traj_eval (SC_EINVAL, SC_EDOMAIN, SC_OK).
 */
int sc_traj_eval_hint(const sc_traj *tr, double t_s, double x[6], double phi_r[3][6],
                      int *hint);

#endif
