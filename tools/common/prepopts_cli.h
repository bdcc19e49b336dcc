/*
 * prepopts_cli.h - the preprocessing options of passsetup.h
 * (prepopts_value, prepopts_flag) as cli_parse table entries, for the two
 * programs that take them (selfcal-replay, selfcal-campaign).  Keep it
 * equal to what prepopts_value and prepopts_flag accept.
 */
#ifndef SELFCAL_TOOLS_PREPOPTS_CLI_H
#define SELFCAL_TOOLS_PREPOPTS_CLI_H

#include "cli.h"

#define PREPOPTS_CLI_OPTIONS                                                                 \
    {"--config", 0, CLI_VALUE}, {"--prep", 0, CLI_VALUE}, {"--latency", 0, CLI_VALUE},      \
    {"--cutoff", 0, CLI_VALUE}, {"--outlier-k", 0, CLI_VALUE},                              \
    {"--refraction-model", 0, CLI_VALUE}, {"--met", 0, CLI_VALUE},                          \
    {"--pipeline", 0, CLI_FLAG}, {"--no-unwrap", 0, CLI_FLAG}, {"--no-noise", 0, CLI_FLAG}, \
    {"--no-outliers", 0, CLI_FLAG}, {"--no-systematic", 0, CLI_FLAG},                       \
    {"--no-timetag", 0, CLI_FLAG}, {"--no-refraction", 0, CLI_FLAG},                        \
    {"--no-cutoff", 0, CLI_FLAG}

#endif
