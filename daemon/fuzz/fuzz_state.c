/*
 * fuzz_state.c - libFuzzer harness for the daemon's state files
 * (daemon/scd_state.c: scd_state_parse, the reader of passes.txt and
 * corrections.txt).  The first byte chooses the file (bit 0: passes or
 * corrections) and whether the harness seals the rest with a valid
 * "end N CRC" line (bit 1), so that both the checksum test and the record
 * parser are fuzzed.  Contract checked: the status is 0 or -1; -1 with a
 * message starting with the file's name; 0 with 0..SCD_STATE_MAX_*
 * records, and the records written back by scd_state_format_* parse again
 * to records that format to the same text (the writer's round trip, on
 * which the fusion's recomputation at start-up relies; compared as text
 * so that a NaN's payload, which %.17g does not print, is not a
 * difference).  Built and run by
 * daemon/fuzz/run.sh.
 */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "scd_state.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static scd_pass_rec P[SCD_STATE_MAX_PASSES], P2[SCD_STATE_MAX_PASSES];
static scd_corr_rec K[SCD_STATE_MAX_CORR], K2[SCD_STATE_MAX_CORR];

/* the records formatted (malloc'd), or NULL when out of memory */
static char *
format(int passes, int n, const scd_pass_rec *p, const scd_corr_rec *k)
{
    char *t = NULL;
    size_t len = 0;
    if ((passes ? scd_state_format_passes(p, n, &t, &len) : scd_state_format_corr(k, n, &t, &len)) < 0)
        return NULL;
    if (!t || strlen(t) != len)
        abort();
    return t;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512], *text, *again, *twice;
    int passes, st, n = -1, n2 = -1;
    if (size < 1)
        return 0;
    passes = !(data[0] & 1);
    if (!(text = fuzz_state_text(data + 1, size - 1, data[0] & 2)))
        return 0;
    memset(err, 'x', sizeof err);
    st = passes ? scd_state_parse(text, "fuzz.txt", P, &n, NULL, NULL, err, sizeof err)
                : scd_state_parse(text, "fuzz.txt", NULL, NULL, K, &n, err, sizeof err);
    free(text);
    if (st == -1) {
        if (memchr(err, '\0', sizeof err) == NULL || strncmp(err, "fuzz.txt", 8) != 0)
            abort();
        return 0;
    }
    if (st != 0 || n < 0 || n > (passes ? SCD_STATE_MAX_PASSES : SCD_STATE_MAX_CORR))
        abort();
    /* the round trip */
    if (!(again = format(passes, n, P, K)))
        return 0;
    st = passes ? scd_state_parse(again, "again.txt", P2, &n2, NULL, NULL, err, sizeof err)
                : scd_state_parse(again, "again.txt", NULL, NULL, K2, &n2, err, sizeof err);
    if (st != 0 || n2 != n) {
        fprintf(stderr, "round trip refused: %s\n", err);
        abort();
    }
    if (!(twice = format(passes, n, P2, K2))) {
        free(again);
        return 0;
    }
    if (strcmp(again, twice) != 0)
        abort();
    free(again);
    free(twice);
    return 0;
}
