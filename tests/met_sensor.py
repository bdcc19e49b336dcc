#!/usr/bin/env python3
"""met_sensor - a station meteorological sensor for the daemon's tests
(sh_selfcald_fault_met; not a test itself).

  --serial LINK       a pty whose slave is linked at LINK; every
                      --interval s one NMEA 0183 MDA sentence
                      ($WIMDA,...,*hh, checksum by the XOR rule)
  --modbus-tcp        a Modbus TCP server on 127.0.0.1 (port chosen by
                      the system): function 04 returns pressure (0.1 hPa,
                      u16), temperature (0.01 C, s16), humidity (0.1 %,
                      u16) at input registers 0..2

What it sends is read from --mode-file before every sentence / reply:
  ok P T RH   good values (hPa, C, %)
  stop        nothing (serial: silence; Modbus: requests left unanswered)
  garbage     serial: lines of noise and MDA sentences with a wrong
              checksum; Modbus: a humidity of 200 % (out of range)
Readiness: "READY PATH|PORT pid=PID" written atomically to --ready-file.
Counters (sent, garbage, requests) to --stats-file, key=value lines,
replaced atomically.  Stops on SIGTERM.
"""
import argparse
import os
import random
import signal
import socket
import struct
import sys
import threading
import time
import tty

stats = {"sent": 0, "garbage": 0, "requests": 0, "unanswered": 0}
lock = threading.Lock()


def atomic(path, text):
    if not path:
        return
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def write_stats(path):
    with lock:
        atomic(path, "".join("%s=%d\n" % kv for kv in stats.items()))


def mode(path):
    try:
        with open(path) as f:
            w = f.read().split()
    except OSError:
        return ("stop",)
    if w and w[0] == "ok" and len(w) == 4:
        return ("ok", float(w[1]), float(w[2]), float(w[3]))
    return (w[0],) if w else ("stop",)


def nmea(body):
    s = 0
    for c in body:
        s ^= ord(c)
    return "$%s*%02X\r\n" % (body, s)


def mda(p, t, rh):
    return nmea("WIMDA,%.4f,I,%.5f,B,%.2f,C,,,%.1f,,,,,,,,,," % (p / 33.8638866667, p / 1000.0,
                                                                  t, rh))


def serve_serial(a):
    master, slave = os.openpty()
    tty.setraw(slave)
    name = os.ttyname(slave)
    tmp = a.serial + ".tmp"
    if os.path.lexists(tmp):
        os.unlink(tmp)
    os.symlink(name, tmp)
    os.replace(tmp, a.serial)
    os.set_blocking(master, False)
    atomic(a.ready_file, "READY %s pid=%d\n" % (name, os.getpid()))
    rnd = random.Random(7)
    while True:
        m = mode(a.mode_file)
        out = b""
        if m[0] == "ok":
            out = mda(m[1], m[2], m[3]).encode()
            stats["sent"] += 1
        elif m[0] == "garbage":
            noise = bytes(rnd.randrange(32, 127) for _ in range(40))
            bad = mda(1000.0, 10.0, 50.0)
            bad = bad[:-5] + "00\r\n"   # wrong checksum
            out = noise + b"\r\n" + bad.encode()
            stats["garbage"] += 2
        try:
            if out:
                os.write(master, out)
        except BlockingIOError:
            pass
        # drain what the daemon might write (nothing expected)
        try:
            os.read(master, 4096)
        except (BlockingIOError, OSError):
            pass
        write_stats(a.stats_file)
        time.sleep(a.interval)


def handle(conn, a):
    buf = b""
    with conn:
        while True:
            try:
                d = conn.recv(512)
            except OSError:
                return
            if not d:
                return
            buf += d
            while len(buf) >= 8:
                tid, proto, length = struct.unpack(">HHH", buf[:6])
                if len(buf) < 6 + length:
                    break
                unit, fn = buf[6], buf[7]
                pdu = buf[8:6 + length]
                buf = buf[6 + length:]
                with lock:
                    stats["requests"] += 1
                m = mode(a.mode_file)
                if m[0] == "stop":
                    with lock:
                        stats["unanswered"] += 1
                    continue
                if fn != 4 or len(pdu) != 4:
                    rep = bytes([fn | 0x80, 1])
                else:
                    start, count = struct.unpack(">HH", pdu)
                    if m[0] == "ok":
                        p, t, rh = m[1], m[2], m[3]
                    else:
                        p, t, rh = 1000.0, 10.0, 200.0
                    regs = [int(round(p * 10)), int(round(t * 100)) & 0xFFFF, int(round(rh * 10))]
                    regs += [0] * 125
                    vals = regs[start:start + count] if start < 3 else [0] * count
                    rep = bytes([4, 2 * count]) + b"".join(struct.pack(">H", v) for v in vals)
                    with lock:
                        stats["sent" if m[0] == "ok" else "garbage"] += 1
                conn.sendall(struct.pack(">HHHB", tid, proto, len(rep) + 1, unit) + rep)
                write_stats(a.stats_file)


def serve_modbus(a):
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    atomic(a.ready_file, "READY %d pid=%d\n" % (srv.getsockname()[1], os.getpid()))
    while True:
        conn, _ = srv.accept()
        threading.Thread(target=handle, args=(conn, a), daemon=True).start()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--serial")
    ap.add_argument("--modbus-tcp", action="store_true")
    ap.add_argument("--mode-file", required=True)
    ap.add_argument("--ready-file", required=True)
    ap.add_argument("--stats-file")
    ap.add_argument("--interval", type=float, default=0.5)
    a = ap.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: os._exit(0))
    if a.serial:
        serve_serial(a)
    elif a.modbus_tcp:
        serve_modbus(a)
    else:
        sys.exit("--serial LINK or --modbus-tcp")


if __name__ == "__main__":
    main()
