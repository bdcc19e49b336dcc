/*
 * netq.c - a directory of network messages (netq.h).  POSIX: open, fsync,
 * rename, opendir.
 */
#define _POSIX_C_SOURCE 200809L
#include "netq.h"
#include "netmsg.h"
#include "textfile.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SUFFIX ".json"

int
netq_name(int kind, const char *radar, const char *id, char *name, size_t n)
{
    if (!netmsg_id_ok(radar))
        return -1;
    if (kind == NETMSG_KIND_RADAR)
        return snprintf(name, n, "%s@desc" SUFFIX, radar) < (int)n ? 0 : -1;
    if (kind == NETMSG_KIND_PASS && netmsg_id_ok(id))
        return snprintf(name, n, "%s@pass@%s" SUFFIX, radar, id) < (int)n ? 0 : -1;
    return -1;
}

int
netq_open(const char *dir, char *err, size_t n)
{
    struct stat sb;
    if (mkdir(dir, 0750) < 0 && errno != EEXIST) {
        snprintf(err, n, "%s: %s", dir, strerror(errno));
        return -1;
    }
    if (stat(dir, &sb) < 0 || !S_ISDIR(sb.st_mode) || access(dir, W_OK | X_OK) < 0) {
        snprintf(err, n, "%s: not a writable directory", dir);
        return -1;
    }
    return 0;
}

static void
sync_dir(const char *dir)
{
    int fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

static int
write_all(int fd, const char *p, size_t len)
{
    while (len > 0) {
        ssize_t k = write(fd, p, len);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return -1;
        p += k;
        len -= (size_t)k;
    }
    return 0;
}

int
netq_put(const char *dir, const char *name, const char *text, size_t len, char *err, size_t n)
{
    char path[1200], tmp[1210];
    int fd, ok;
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path) {
        snprintf(err, n, "%s/%s: path too long", dir, name);
        return -1;
    }
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    if ((fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0640)) < 0) {
        snprintf(err, n, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    ok = write_all(fd, text, len) == 0 && fsync(fd) == 0;
    ok = close(fd) == 0 && ok;
    if (!ok || rename(tmp, path) < 0) {
        snprintf(err, n, "%s: %s", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    sync_dir(dir);
    return 0;
}

static int
cmp_name(const void *a, const void *b)
{
    return strcmp(a, b);
}

int
netq_list(const char *dir, char (**names)[NETQ_NAME_MAX], char *err, size_t n)
{
    DIR *dp = opendir(dir);
    struct dirent *e;
    int cnt = 0, cap = 0;
    *names = NULL;
    if (!dp) {
        snprintf(err, n, "%s: %s", dir, strerror(errno));
        return -1;
    }
    while ((e = readdir(dp))) {
        size_t len = strlen(e->d_name);
        if (len <= strlen(SUFFIX) || len >= NETQ_NAME_MAX || !strchr(e->d_name, '@') ||
            strcmp(e->d_name + len - strlen(SUFFIX), SUFFIX))
            continue;
        if (cnt == cap) {
            char (*g)[NETQ_NAME_MAX] = realloc(*names, (size_t)(cap = cap ? 2 * cap : 64) *
                                                        sizeof **names);
            if (!g) {
                closedir(dp);
                free(*names);
                *names = NULL;
                snprintf(err, n, "%s: out of memory", dir);
                return -1;
            }
            *names = g;
        }
        memcpy((*names)[cnt++], e->d_name, len + 1);
    }
    closedir(dp);
    if (cnt > 1)
        qsort(*names, (size_t)cnt, sizeof **names, cmp_name);
    return cnt;
}

char *
netq_read(const char *dir, const char *name, size_t *len, char *err, size_t n)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return textfile_read(path, NETQ_MAX_BYTES, len, err, n);
}

int
netq_remove(const char *dir, const char *name)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (unlink(path) < 0 && errno != ENOENT)
        return -1;
    sync_dir(dir);
    return 0;
}
