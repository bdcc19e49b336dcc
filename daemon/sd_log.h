/*
 * sd_log.h - selfcald's logging: syslog (which the journal collects) or
 * stderr, with levels, and one counter for every kind of fault so that
 * nothing that goes wrong at run time is silently dropped: it is logged,
 * counted, and the daemon carries on (STYLE.md: fatal only at start-up).
 *
 * Thread-safe (the estimation worker logs too).  Prefix sd_log_.
 */
#ifndef SELFCAL_SD_LOG_H
#define SELFCAL_SD_LOG_H

#include <syslog.h>

/* kinds of fault, each counted (selfcalctl status shows them) */
typedef enum {
    SD_F_CONFIG = 0,      /* a reload refused (the old configuration kept) */
    SD_F_PORT,            /* a port could not be opened, or went away */
    SD_F_MODBUS,          /* a Modbus request failed or timed out */
    SD_F_FRAME,           /* frames with bad CRC / garbage / truncation */
    SD_F_CLOCK,           /* host clock jumped or timing sync lost */
    SD_F_TIME_ORDER,      /* a sample whose time went backwards */
    SD_F_STATE,           /* a state file could not be written */
    SD_F_DISK_FULL,       /* ENOSPC / EDQUOT / EFBIG while writing */
    SD_F_PASS_OVERFLOW,   /* a pass longer than the pass buffer */
    SD_F_QUEUE_FULL,      /* a finished pass dropped: worker queue full */
    SD_F_ESTIMATE,        /* an estimation that failed */
    SD_F_INCONSISTENT,    /* a pass that disagreed with the fused estimate */
    SD_F_WB_VERIFY,       /* a write-back whose read-back did not match */
    SD_F_WB_ALARM,        /* write-back stopped (verify failures, limits) */
    SD_F_CONTROL,         /* a malformed or refused control request */
    SD_F_N
} sd_fault;

/* sd_log_init - level LOG_ERR..LOG_DEBUG; to_stderr 1: stderr (tests,
 * foreground), 0: syslog with ident "selfcald" */
void sd_log_init(int level, int to_stderr);
void sd_log_fini(void);
void sd_log_set_level(int level);

void sd_log(int level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* sd_log_fault - count one fault of kind k and log it at LOG_WARNING */
void sd_log_fault(sd_fault k, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* sd_log_fault_count - count n faults of kind k without a log line: for
 * faults that come by the thousand (a garbage storm's bad frames), whose
 * caller logs a summary at a bounded rate instead */
void sd_log_fault_count(sd_fault k, unsigned long n);

unsigned long sd_log_count(sd_fault k);
const char *sd_log_fault_name(sd_fault k);

/* level names err, warning, notice, info, debug <-> LOG_* (-1 unknown) */
int sd_log_level_from_name(const char *s);

#endif
