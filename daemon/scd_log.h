/*
 * scd_log.h - selfcald's logging: syslog (which the journal collects) or
 * stderr, with levels, and one counter for every kind of fault so that
 * nothing that goes wrong at run time is silently dropped: it is logged,
 * counted, and the daemon carries on (STYLE.md: fatal only at start-up).
 *
 * Thread-safe (the estimation worker logs too).  Prefix scd_log_.
 */
#ifndef SELFCAL_SD_LOG_H
#define SELFCAL_SD_LOG_H

#include <syslog.h>

/* kinds of fault, each counted (selfcalctl status shows them) */
typedef enum {
    SCD_F_CONFIG = 0,      /* a reload refused (the old configuration kept) */
    SCD_F_PORT,            /* a port could not be opened, or went away */
    SCD_F_MODBUS,          /* a Modbus request failed or timed out */
    SCD_F_FRAME,           /* frames with bad CRC / garbage / truncation */
    SCD_F_CLOCK,           /* host clock jumped or timing sync lost */
    SCD_F_TIME_ORDER,      /* a sample whose time went backwards */
    SCD_F_STATE,           /* a state file could not be written */
    SCD_F_DISK_FULL,       /* ENOSPC / EDQUOT / EFBIG while writing */
    SCD_F_PASS_OVERFLOW,   /* a pass longer than the pass buffer */
    SCD_F_QUEUE_FULL,      /* a finished pass dropped: worker queue full */
    SCD_F_ESTIMATE,        /* an estimation that failed */
    SCD_F_INCONSISTENT,    /* a pass that disagreed with the fused estimate */
    SCD_F_WB_VERIFY,       /* a write-back whose read-back did not match */
    SCD_F_WB_ALARM,        /* write-back stopped (verify failures, limits) */
    SCD_F_CONTROL,         /* a malformed or refused control request */
    SCD_F_EOP,             /* the EOP file missing, damaged, or stale */
    SCD_F_MET,             /* the met sensor: port lost, garbage, stale */
    SCD_F_N
} scd_fault;

/* scd_log_init - level LOG_ERR..LOG_DEBUG; to_stderr 1: stderr (tests,
 * foreground), 0: syslog with ident "selfcald" */
void scd_log_init(int level, int to_stderr);
void scd_log_fini(void);
void scd_log_set_level(int level);

void scd_log(int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* scd_log_fault - count one fault of kind k and log it at LOG_WARNING */
void scd_log_fault(scd_fault k, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* scd_log_fault_count - count n faults of kind k without a log line: for
 * faults that come by the thousand (a garbage storm's bad frames), whose
 * caller logs a summary at a bounded rate instead */
void scd_log_fault_count(scd_fault k, unsigned long n);

unsigned long scd_log_count(scd_fault k);
const char *scd_log_fault_name(scd_fault k);

/* level names err, warning, notice, info, debug <-> LOG_* (-1 unknown) */
int scd_log_level_from_name(const char *s);

#endif
