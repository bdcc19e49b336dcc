/*
 * netq.h - a directory of network messages (netmsg.h), one file each:
 * the durable queue a radar's publisher sends from (a message is written
 * and fsynced before it is published and removed only when the broker has
 * acknowledged it, so a broker that is down, or a process that is killed,
 * loses no pass: what is left is sent again, and the solver's store makes
 * the repeats harmless), and the solver's record of what it accepted.
 *
 * Names: RADAR@desc.json and RADAR@pass@PASS_ID.json ('@' is in no id, so
 * a name is one message's and no other's).  A file is written to a
 * temporary beside it, fsynced, renamed, and the directory fsynced.
 *
 * Prefix netq_.
 */
#ifndef SELFCAL_SUPPORT_NETQ_H
#define SELFCAL_SUPPORT_NETQ_H

#include <stddef.h>

#define NETQ_NAME_MAX 160
#define NETQ_MAX_BYTES (64L << 20)    /* one message at most */

/* netq_name - the file name of a message (kind NETMSG_KIND_RADAR or
 * _PASS; id NULL for a description); 0, or -1 (an invalid id) */
int netq_name(int kind, const char *radar, const char *id, char *name, size_t n);

/* netq_open - dir made when missing (one level, mode 0750); 0, or -1 with
 * "DIR: why" */
int netq_open(const char *dir, char *err, size_t n);

/* netq_put - text[len] as dir/name, durably; 0, or -1 with "PATH: why" */
int netq_put(const char *dir, const char *name, const char *text, size_t len, char *err,
             size_t n);

/* netq_list - the messages' names in dir, sorted (malloc'd array of
 * NETQ_NAME_MAX each; free()); the count, or -1 with "DIR: why" */
int netq_list(const char *dir, char (**names)[NETQ_NAME_MAX], char *err, size_t n);

/* netq_read - dir/name's bytes (malloc'd, NUL-terminated), *len; NULL with
 * "PATH: why" */
char *netq_read(const char *dir, const char *name, size_t *len, char *err, size_t n);

/* netq_remove - dir/name removed (its removal fsynced); 0, or -1 */
int netq_remove(const char *dir, const char *name);

#endif
