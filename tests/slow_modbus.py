#!/usr/bin/env python3
"""slow_modbus - a Modbus TCP server that sends every reply one byte at a
time, --drip-ms apart (for sh_selfcald_hostile_slowmb; not a test itself).

It answers function 04 (read input registers) and 03 (read holding
registers) with zeros, and 16 (write registers) with the usual echo, for
any unit id; the first --silent requests get no reply at all (the master
times out), the next --fast replies go out whole, the rest drip.  A
reply at 0.4 s a byte stays inside libmodbus's default byte timeout
(0.5 s), so a master that trusts libmodbus's timeouts waits the whole
reply: 61 bytes for the daemon's default map, 24 s.

Readiness: "READY modbus-tcp 127.0.0.1:PORT pid=PID" on stdout and in
--ready-file (written atomically).  --stats-file: key=value lines, replaced
atomically after every event: connections, requests, replies_done,
replies_cut (the client closed while the reply dripped), and conn_t (the
monotonic times of the connections, s, comma-separated).  Stops on
SIGTERM.
"""
import argparse
import os
import signal
import socket
import struct
import sys
import threading
import time

lock = threading.Lock()
stats = {"connections": 0, "requests": 0, "unanswered": 0, "replies_done": 0,
         "replies_cut": 0}
conn_t = []


def write_stats(path):
    if not path:
        return
    with lock:
        text = "".join("%s=%d\n" % kv for kv in stats.items())
        text += "conn_t=%s\n" % ",".join("%.3f" % t for t in conn_t)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def reply_for(req):
    """the reply ADU to one request ADU (MBAP + PDU)"""
    tid, _, _, unit, fc = struct.unpack(">HHHBB", req[:8])
    if fc in (3, 4):
        n = struct.unpack(">H", req[10:12])[0]
        pdu = struct.pack(">BB", fc, 2 * n) + b"\0\0" * n
    elif fc == 16:
        pdu = req[7:12]
    else:
        pdu = struct.pack(">BB", fc | 0x80, 1)
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1, unit) + pdu


def recv_exact(c, n):
    b = b""
    while len(b) < n:
        k = c.recv(n - len(b))
        if not k:
            return None
        b += k
    return b


def serve(c, a):
    try:
        while True:
            head = recv_exact(c, 7)
            if head is None:
                return
            body = recv_exact(c, struct.unpack(">H", head[4:6])[0] - 1)
            if body is None:
                return
            rep = reply_for(head + body)
            with lock:
                stats["requests"] += 1
                silent = stats["requests"] <= a.silent
                fast = stats["requests"] <= a.silent + a.fast
                stats["unanswered"] += silent
            write_stats(a.stats_file)
            if silent:
                continue
            try:
                if fast:
                    c.sendall(rep)
                else:
                    for i in range(len(rep)):
                        time.sleep(a.drip_ms / 1000.0)
                        c.sendall(rep[i:i + 1])
            except OSError:
                with lock:
                    stats["replies_cut"] += 1
                write_stats(a.stats_file)
                return
            with lock:
                stats["replies_done"] += 1
            write_stats(a.stats_file)
    except OSError:
        return
    finally:
        c.close()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--port", type=int, default=0)
    p.add_argument("--drip-ms", type=float, default=400.0)
    p.add_argument("--silent", type=int, default=0, help="requests not answered first")
    p.add_argument("--fast", type=int, default=0, help="replies sent whole next")
    p.add_argument("--ready-file")
    p.add_argument("--stats-file")
    a = p.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: os._exit(0))
    ls = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    ls.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    ls.bind(("127.0.0.1", a.port))
    ls.listen(8)
    line = "READY modbus-tcp 127.0.0.1:%d pid=%d\n" % (ls.getsockname()[1], os.getpid())
    write_stats(a.stats_file)
    if a.ready_file:
        with open(a.ready_file + ".tmp", "w") as f:
            f.write(line)
        os.replace(a.ready_file + ".tmp", a.ready_file)
    sys.stdout.write(line)
    sys.stdout.flush()
    while True:
        c, _ = ls.accept()
        c.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        with lock:
            stats["connections"] += 1
            conn_t.append(time.monotonic())
        write_stats(a.stats_file)
        threading.Thread(target=serve, args=(c, a), daemon=True).start()


if __name__ == "__main__":
    main()
