/*
 * selfcalctl - talk to selfcald over its control socket.
 *
 * usage: selfcalctl [--socket PATH] [--json] COMMAND
 *   COMMAND: status | passes | corrections | approve | pause | resume
 *
 * Exit status: 0 the daemon answered (for approve: and approved); 1 the
 * daemon refused (approve with no proposal ...); 2 usage error; 3 cannot
 * reach the daemon (socket missing, permission: the user must be in the
 * socket's group).
 */
#define _GNU_SOURCE /* memmem */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#define DEFAULT_SOCKET "/run/selfcal/control.sock"

static const char usage_text[] =
    "usage: selfcalctl [--socket PATH] [--json] COMMAND\n"
    "  status       units, link health, time sync, current pass, last and fused\n"
    "               estimates, write-back state, fault counters\n"
    "  passes       every recorded pass and its estimate\n"
    "  corrections  the history of corrections written\n"
    "  approve      write the proposed correction (write-back mode propose)\n"
    "  pause        stop writing corrections\n"
    "  resume       allow writing again (clears a write-back alarm)\n"
    "  --socket PATH  control socket (default " DEFAULT_SOCKET ")\n"
    "  --json         one JSON object instead of text\n"
    "Exit status: 0 ok; 1 refused by the daemon; 2 usage; 3 daemon unreachable.\n";

static const char *const commands[] = {"status", "passes", "corrections", "approve", "pause",
                                       "resume"};

static int
talk(const char *path, const char *cmd, int json)
{
    struct sockaddr_un a;
    char buf[4096], req[64];
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0), refused = 0;
    ssize_t n;
    memset(&a, 0, sizeof(a));
    a.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof(a.sun_path)) {
        fprintf(stderr, "selfcalctl: socket path too long\n");
        return 2;
    }
    memcpy(a.sun_path, path, strlen(path) + 1);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof(a)) < 0) {
        fprintf(stderr, "selfcalctl: %s: %s\n", path, strerror(errno));
        return 3;
    }
    snprintf(req, sizeof(req), "%s%s\n", cmd, json ? " json" : "");
    if (write(fd, req, strlen(req)) != (ssize_t)strlen(req)) {
        fprintf(stderr, "selfcalctl: %s: write: %s\n", path, strerror(errno));
        close(fd);
        return 3;
    }
    while ((n = read(fd, buf, sizeof(buf))) > 0) {
        fwrite(buf, 1, (size_t)n, stdout);
        if (!strcmp(cmd, "approve") && (memmem(buf, (size_t)n, "\"ok\": false", 11) ||
                                        memmem(buf, (size_t)n, "no proposal", 11) ||
                                        memmem(buf, (size_t)n, "alarm raised", 12)))
            refused = 1;
    }
    close(fd);
    return refused;
}

int
main(int argc, char **argv)
{
    const char *path = DEFAULT_SOCKET, *cmd = NULL;
    int i, k, json = 0;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help"))
            return fputs(usage_text, stdout), 0;
        if (!strcmp(argv[i], "--json"))
            json = 1;
        else if (!strcmp(argv[i], "--socket") && i + 1 < argc)
            path = argv[++i];
        else if (!cmd && argv[i][0] != '-')
            cmd = argv[i];
        else
            return fprintf(stderr, "selfcalctl: bad argument '%s'\n%s", argv[i], usage_text), 2;
    }
    for (k = 0; cmd && k < 6; k++)
        if (!strcmp(cmd, commands[k]))
            return talk(path, cmd, json);
    fprintf(stderr, "selfcalctl: %s\n%s", cmd ? "unknown command" : "no command", usage_text);
    return 2;
}
