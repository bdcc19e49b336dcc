/*
 * replay_multi.h - selfcal-replay's multi-arc mode (issue 5): several
 * observation files, each tagged with its radar and satellite, solved
 * jointly with lib/multiarc.c.
 *
 *   selfcal-replay --mode linked|indep --radar NAME=LAT,LON,H[,ref][,dt] ...
 *                  --obs FILE@RADAR@SAT ... [model options] [--json OUT]
 *
 * linked: the files of one satellite share one state (passes linked through
 * the dynamics); indep: every file has its own state, the biases are
 * common.  A radar marked ref is held fixed at zero bias (a calibrated
 * reference); dt estimates its time-tag bias.
 */
#ifndef SELFCAL_TOOLS_REPLAY_MULTI_H
#define SELFCAL_TOOLS_REPLAY_MULTI_H

/* 1 if argv asks for the multi-arc mode (a --mode or --obs option) */
int replay_multi_wanted(int argc, char **argv);

/* selfcal-replay's exit status for an sc_status of a solve (both modes):
 * 0 ok, 1 bad data, 3 not converged, 4 ill-posed, 5 too few data,
 * 6 internal */
int replay_exit_code(int status);

/* run it; returns selfcal-replay's exit status */
int replay_multi_main(int argc, char **argv);

#endif
