#!/usr/bin/env python3
"""analyze.py - the figures of bench/daemon/run.sh from what it left in WORK.

usage: analyze.py WORK [--json FILE]

Reads, per phase directory (serial, modbus, latency, mblat): the snapshots
snap.* (time, utime+stime ticks, schedstat ns, VmRSS, VmHWM, heap counters
of bench/malloc_count.c), the captures (state/captures/*.cap: every read
with its CLOCK_REALTIME receive time; docs/wire-protocols.md "Captures"),
the time-stamped log (bench/daemon/tstamp.c: REALTIME MONO line), the
hand-off trace (bench/daemon/handoff_trace.c), the backtraces (mc.trace),
and prints one table: quantity, target, measured, verdict.
"""
import json
import os
import re
import struct
import subprocess
import sys

CLK_TCK = os.sysconf("SC_CLK_TCK")
MIB = 1024.0


def read_kv(path):
    d = {}
    if not os.path.exists(path):
        return d
    for line in open(path):
        for part in line.split():
            if "=" in part:
                k, v = part.split("=", 1)
                d[k] = v
    return d


def snap(d, name):
    s = read_kv(os.path.join(d, "snap." + name))
    return {k: float(v) for k, v in s.items()} if s else None


def cpu(s0, s1):
    """% of one core: (ticks, schedstat) over the interval"""
    dt = s1["t_real"] - s0["t_real"]
    ticks = (s1["ticks"] - s0["ticks"]) / CLK_TCK / dt * 100.0
    sched = (s1["sched_ns"] - s0["sched_ns"]) * 1e-9 / dt * 100.0
    return ticks, sched, dt


def allocs(s0, s1):
    keys = ["malloc", "calloc", "realloc", "posix_memalign", "aligned_alloc", "memalign"]
    if "mc_malloc" not in s0 or "mc_malloc" not in s1:
        return None
    a = sum(s1["mc_" + k] - s0["mc_" + k] for k in keys)
    return {"allocs": a, "frees": s1["mc_free"] - s0["mc_free"],
            "main": s1["mc_main"] - s0["mc_main"], "other": s1["mc_other"] - s0["mc_other"],
            "bytes": s1["mc_bytes"] - s0["mc_bytes"],
            "by_kind": {k: s1["mc_" + k] - s0["mc_" + k] for k in keys}}


# ---- captures -------------------------------------------------------------

def capture_records(d):
    """(type, port, t_real, data) of every record of the phase's captures"""
    out = []
    lst = os.path.join(d, "captures")
    paths = [p.strip() for p in open(lst)] if os.path.exists(lst) else []
    for p in paths:
        if not p:
            continue
        b = open(p, "rb").read()
        i = b.find(b"# end\n")
        if i < 0:
            continue
        i += 6
        while i + 24 <= len(b):
            if b[i] != 0xCA or b[i + 1] != 0x9E:
                break
            typ, port = b[i + 2], b[i + 3]
            sec, ns, n = struct.unpack(">qII", b[i + 4:i + 20])
            if i + 24 + n > len(b):
                break
            out.append((typ, port, sec + ns * 1e-9, b[i + 20:i + 20 + n]))
            i += 24 + n
    out.sort(key=lambda r: r[2])
    return out


def serial_frames(recs, t0, t1):
    """angle and range frames completed in reads received in [t0, t1]"""
    buf = b""
    ang = rng = 0
    for typ, _, t, data in recs:
        if typ != 1:
            continue
        buf += data
        while True:
            j = buf.find(b"\xeb\x90")
            if j < 0:
                buf = buf[-1:]
                break
            buf = buf[j:]
            if len(buf) < 4 or len(buf) < buf[2]:
                break
            ln, ty = buf[2], buf[3]
            if t0 <= t <= t1:
                if ty == 1:
                    ang += 1
                elif ty == 2:
                    rng += 1
            buf = buf[max(ln, 2):]
    return ang, rng


def modbus_polls(recs, t0, t1):
    """input-block images received in [t0, t1] and how many new samples
    they carried (the time-tag registers doy, sod, subsec of the default
    map, input 3..7, changed; the counter register counts replies)"""
    polls = new = 0
    last = None
    for typ, _, t, data in recs:
        if typ != 3 or len(data) < 22 or data[0] != 4:
            continue
        c = data[12:22]
        if t0 <= t <= t1:
            polls += 1
            if c != last:
                new += 1
        last = c
    return polls, new


# ---- backtraces -----------------------------------------------------------

def symbolise(traces):
    want = {}
    for tr in traces:
        for mod, off, _ in tr["frames"]:
            want.setdefault(mod, set()).add(off)
    names = {}
    for mod, offs in want.items():
        offs = sorted(offs)
        if mod == "?" or not os.path.exists(mod):
            continue
        try:
            r = subprocess.run(["addr2line", "-f", "-p", "-C", "-e", mod] + offs,
                               capture_output=True, text=True, timeout=60)
            lines = r.stdout.splitlines()
        except (OSError, subprocess.SubprocessError):
            lines = []
        for off, line in zip(offs, lines):
            line = re.sub(r" \(discriminator \d+\)", "", line)
            m = re.match(r"(\S+) at (.*)", line)
            if m:
                fn, where = m.group(1), m.group(2)
                where = "" if where.startswith("??") else os.path.basename(where)
                names[(mod, off)] = fn + ("" if not where else " (" + where + ")")
    return names


def read_traces(path):
    traces, cur = [], None
    if not os.path.exists(path):
        return traces
    for line in open(path, errors="replace"):
        if line.startswith("alloc "):
            p = line.split()
            cur = {"kind": p[1], "size": int(p[2]), "tid": p[3], "frames": [],
                   "mono": float(p[4][5:]) if len(p) > 4 and p[4].startswith("mono=") else None}
        elif line.startswith("end") and cur is not None:
            traces.append(cur)
            cur = None
        elif line.startswith("  ") and cur is not None:
            p = line.split()
            cur["frames"].append((p[0], p[1].replace("+", ""), p[2] if len(p) > 2 else "?"))
    return traces


def alloc_sites(d):
    traces = read_traces(os.path.join(d, "mc.trace"))
    if not traces:
        return []
    names = symbolise(traces)
    sites = {}
    for tr in traces:
        chain = []
        for mod, off, s in tr["frames"]:
            if "malloc_count" in os.path.basename(mod):
                continue  # the shim's own frames (inlining varies)
            n = names.get((mod, off))
            if n is None or n.startswith("??"):
                n = s if s != "?" else os.path.basename(mod) + "+" + off
            chain.append(n)
            if len(chain) >= 8:
                break
        key = (tr["kind"], " <- ".join(chain))
        e = sites.setdefault(key, {"kind": tr["kind"], "count": 0, "sizes": set(), "stack": chain})
        e["count"] += 1
        e["sizes"].add(tr["size"])
    out = sorted(sites.values(), key=lambda e: -e["count"])
    for e in out:
        e["sizes"] = sorted(e["sizes"])
    return out


# ---- logs -----------------------------------------------------------------

def read_log(d):
    out = []
    p = os.path.join(d, "log")
    if not os.path.exists(p):
        return out
    for line in open(p, errors="replace"):
        p3 = line.rstrip("\n").split(" ", 2)
        if len(p3) == 3:
            try:
                out.append((float(p3[0]), float(p3[1]), p3[2]))
            except ValueError:
                pass
    return out


def read_handoff(d):
    ev = []
    p = os.path.join(d, "handoff.trace")
    if not os.path.exists(p):
        return ev
    for line in open(p):
        f = line.split()
        if len(f) == 5:
            ev.append({"what": f[0], "real": float(f[1]), "mono": float(f[2]),
                       "tid": int(f[3]), "dur": float(f[4])})
    return ev


# ---- the table ------------------------------------------------------------

ROWS = []


def row(q, target, measured, verdict=""):
    ROWS.append({"quantity": q, "target": target, "measured": measured, "verdict": verdict})


def verdict(ok):
    return "met" if ok else "NOT MET"


def steady_rows(d, label, details):
    meta = read_kv(os.path.join(d, "meta"))
    i0, i1, w0, w1, end = (snap(d, n) for n in ("idle0", "idle1", "win0", "win1", "end"))
    if not (w0 and w1):
        row(label + ": phase", "", "no data (failed?)", "")
        return
    recs = capture_records(d)
    ck, cs, dt = cpu(w0, w1)
    det = {"window_s": dt}
    row(label + ": CPU in a pass, % of one core", "< 1 %",
        "%.2f %% (schedstat %.2f %%) over %.0f s" % (ck, cs, dt), verdict(max(ck, cs) < 1.0))
    det.update(cpu_pass_ticks_pct=ck, cpu_pass_sched_pct=cs)
    if "voluntary_ctxt_switches" in w0:
        wk = (w1["voluntary_ctxt_switches"] - w0["voluntary_ctxt_switches"]) / dt
        row(label + ":   main-thread wake-ups in the pass", "", "%.0f /s" % wk, "")
        det["wakeups_per_s"] = wk
    if i0 and i1:
        ik, isc, idt = cpu(i0, i1)
        row(label + ": CPU idle (no pass), % of one core", "< 1 %",
            "%.2f %% (schedstat %.2f %%) over %.0f s" % (ik, isc, idt), verdict(max(ik, isc) < 1.0))
        det.update(cpu_idle_ticks_pct=ik, cpu_idle_sched_pct=isc, idle_s=idt)
    rss = max(w0["VmRSS"], w1["VmRSS"]) / MIB
    row(label + ": VmRSS in the pass", "< 16 MiB", "%.1f MiB" % rss, verdict(rss < 16))
    if i1:
        row(label + ": VmRSS idle", "< 16 MiB", "%.1f MiB" % (i1["VmRSS"] / MIB),
            verdict(i1["VmRSS"] / MIB < 16))
    hwm = (end or w1)["VmHWM"] / MIB
    row(label + ": VmHWM (peak so far)", "< 16 MiB", "%.1f MiB" % hwm, verdict(hwm < 16))
    det.update(vmrss_pass_mib=rss, vmhwm_mib=hwm, vmrss_idle_mib=i1["VmRSS"] / MIB if i1 else None)
    if label == "serial":
        ang, rng = serial_frames(recs, w0["t_real"], w1["t_real"])
        frames = ang + rng
        row(label + ": frames received in the window", "100 Hz + 100 Hz",
            "%d angles + %d range = %.1f + %.1f Hz" % (ang, rng, ang / dt, rng / dt),
            verdict(ang / dt > 95 and rng / dt > 95))
        det.update(frames_angles=ang, frames_range=rng)
        unit = "frame"
    else:
        polls, new = modbus_polls(recs, w0["t_real"], w1["t_real"])
        frames = polls
        row(label + ": polls / new samples in the window", "100 Hz samples",
            "%d polls (%.0f Hz), %d new samples (%.1f Hz)" % (polls, polls / dt, new, new / dt),
            verdict(new / dt > 95))
        det.update(polls=polls, new_samples=new)
        unit = "poll"
    s0, s1 = _ctl(d, "st.win0"), _ctl(d, "st.win1")
    if s0 and s1:
        det["daemon_samples_window_approx"] = s1["units"]["samples"] - s0["units"]["samples"]
    a = allocs(w0, w1)
    if a is not None and frames > 0:
        row(label + ": heap allocations per " + unit + " in the pass", "0",
            "%.4f (%d allocations, %d frees, %d on the main thread, over %d %ss)"
            % (a["allocs"] / frames, a["allocs"], a["frees"], a["main"], frames, unit),
            verdict(a["allocs"] == 0))
        det["allocs_window"] = a
    if i0 and i1:
        ai = allocs(i0, i1)
        if ai is not None:
            row(label + ": heap allocations idle", "0",
                "%d in %.0f s (%d frees)" % (ai["allocs"], i1["t_real"] - i0["t_real"], ai["frees"]),
                verdict(ai["allocs"] == 0))
            det["allocs_idle"] = ai
    sites = alloc_sites(d)
    det["alloc_sites"] = sites
    det["meta"] = meta
    details[label] = det


def _ctl(d, name):
    p = os.path.join(d, name + ".json")
    try:
        return json.load(open(p))
    except (OSError, ValueError):
        return None


def latency_rows(d, label, details):
    log = read_log(d)
    ev = read_handoff(d)
    end = snap(d, "end")
    ver = [x for x in log if re.search(r"write-back \d+ verified", x[2])]
    det = {}
    passes = [(x, re.search(r"pass (\d+): bias .*?, (\d+) ms, fusion", x[2])) for x in log]
    passes = [(x, m) for x, m in passes if m]
    for x, m in passes:
        det.setdefault("estimation_ms", []).append(int(m.group(2)))
    if not ver:
        row(label + ": pass end -> verified write-back", "< 200 ms", "no verified write-back", "NOT MET")
        det["log_tail"] = [x[2] for x in log[-10:]]
        details[label] = det
        return
    v = ver[-1]
    pl = [(x, m) for x, m in passes if x[1] <= v[1]]
    if not pl:
        row(label + ": pass end -> verified write-back", "< 200 ms", "no pass line before it", "?")
        return
    p, m = pl[-1]
    run_s = int(m.group(2)) * 1e-3
    prev = pl[-2][0][1] if len(pl) > 1 else 0.0
    subs = [e for e in ev if e["what"] == "submit" and prev < e["mono"] <= p[1]]
    if not subs:
        row(label + ": pass end -> verified write-back", "< 200 ms", "no hand-off event", "?")
        return
    s = subs[-1]
    wakes = [e for e in ev if e["what"] == "wake" and e["mono"] >= s["mono"]]
    wk = wakes[0] if wakes else None
    recs = capture_records(d)
    rx = [r for r in recs if r[0] in (1, 3) and r[2] <= s["real"]]
    if label != "latency":
        # Modbus: the unit repeats its last sample between passes; the last
        # poll that carried a new sample is the pass's last frame
        last_c, last_t = None, None
        for typ, _, t, data in rx:
            if typ == 3 and len(data) >= 22 and data[0] == 4:
                c = data[12:22]
                if c != last_c:
                    last_t = t
                last_c = c
        t_last = last_t
    else:
        t_last = rx[-1][2] if rx else None
    total = v[1] - s["mono"]
    row(label + ": pass end (quiet detected) -> verified write-back", "< 200 ms",
        "%.0f ms" % (total * 1e3), verdict(total < 0.2))
    if t_last is not None:
        row(label + ":   last frame -> pass end (quiet detection)", "max_gap_s = 1 s",
            "%.0f ms" % ((s["real"] - t_last) * 1e3), "")
        row(label + ":   last frame -> verified write-back", "",
            "%.0f ms" % ((v[0] - t_last) * 1e3), "")
    fs = [e for e in ev if e["what"] == "fsync" and s["mono"] <= e["mono"] <= v[1]]
    if wk:
        row(label + ":   queueing (hand-off -> worker starts)", "",
            "%.2f ms" % ((wk["mono"] - s["mono"]) * 1e3), "")
        t_est_end = wk["mono"] + run_s
    else:
        t_est_end = s["mono"] + run_s
    f_est = sum(e["dur"] for e in fs if e["mono"] < t_est_end)
    row(label + ":   estimation + report (worker, logged)", "",
        "%.0f ms (fsync inside: %.0f ms)" % (run_s * 1e3, f_est * 1e3), "")
    # the report's first large buffer marks where the estimation ended
    # (scd_worker_estimate: sc_estimate, then write_pass_report)
    t0w = wk["mono"] if wk else s["mono"]
    rep = [t["mono"] for t in read_traces(os.path.join(d, "mc.trace"))
           if t["mono"] and t0w <= t["mono"] <= t_est_end
           and any(f[2] == "report_write" or "report" in f[2] for f in t["frames"])]
    if not rep:
        inwin = [t for t in read_traces(os.path.join(d, "mc.trace"))
                 if t["mono"] and t0w <= t["mono"] <= t_est_end]
        names = symbolise(inwin)
        for t in inwin:
            if any("report_write" in names.get((f[0], f[1]), "") for f in t["frames"]):
                rep.append(t["mono"])
    if rep:
        t_rep = min(rep)
        row(label + ":     of which pipeline + sc_estimate (to the report's first buffer)", "",
            "%.0f ms" % ((t_rep - t0w) * 1e3), "")
        row(label + ":     of which report.json/html + TDM (from it)", "",
            "%.0f ms" % ((t_est_end - t_rep) * 1e3), "")
        det.update(estimate_ms=(t_rep - t0w) * 1e3, report_ms=(t_est_end - t_rep) * 1e3)
    f_rec = sum(e["dur"] for e in fs if t_est_end <= e["mono"] < p[1])
    row(label + ":   result back, fusion, pass record", "",
        "%.0f ms (fsync: %.0f ms)" % ((p[1] - t_est_end) * 1e3, f_rec * 1e3), "")
    f_wb = sum(e["dur"] for e in fs if e["mono"] >= p[1])
    row(label + ":   write + read-back + correction records", "",
        "%.0f ms (fsync: %.0f ms, %d calls)" % ((v[1] - p[1]) * 1e3, f_wb * 1e3,
                                               sum(1 for e in fs if e["mono"] >= p[1])), "")
    pj = _ctl(d, "passes")
    if pj:
        det["passes"] = [{"samples": q["samples"], "duration_s": q["duration_s"],
                          "estimated": q["estimated"]} for q in pj.get("passes", [])]
        n = [q["samples"] for q in pj.get("passes", []) if q["estimated"]]
        if n:
            row(label + ": points in the written pass", "60,000", "%d" % n[-1], "")
    if end and "mc_peak" in end:
        row(label + ": heap allocated at its peak (virtual)", "", "%.1f MiB (%d allocations >= 1 MiB)"
            % (end["mc_peak"] / 1048576.0, end["mc_big"]), "")
        det["heap_peak_mib"] = end["mc_peak"] / 1048576.0
        det["big_allocations"] = alloc_sites(d)
    if end:
        hwm = end["VmHWM"] / MIB
        row(label + ": VmHWM after two 10-minute estimations", "< 16 MiB", "%.1f MiB" % hwm,
            verdict(hwm < 16))
        det["vmhwm_mib"] = hwm
        det["vmrss_end_mib"] = end["VmRSS"] / MIB
    det.update(total_ms=total * 1e3, run_ms=run_s * 1e3,
               fsyncs=[(round((e["mono"] - s["mono"]) * 1e3, 1), round(e["dur"] * 1e3, 2), e["tid"])
                       for e in fs])
    det["meta"] = read_kv(os.path.join(d, "meta"))
    details[label] = det


def main():
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 2
    w = args[0]
    jpath = args[args.index("--json") + 1] if "--json" in args else None
    details = {}
    run = read_kv(os.path.join(w, "run.meta"))
    for ph, fn in (("serial", steady_rows), ("latency", latency_rows),
                   ("modbus", steady_rows), ("mblat", latency_rows)):
        d = os.path.join(w, ph)
        if os.path.isdir(d):
            fn(d, ph, details)
    cw = [max(len(r[k]) for r in ROWS + [{"quantity": "quantity", "target": "target",
                                          "measured": "measured", "verdict": "verdict"}])
          for k in ("quantity", "target", "measured")]
    print("selfcald resources, commit %s (%s modified tracked files), %d cores" %
          (run.get("commit", "?"), run.get("dirty_files", "?"), os.cpu_count()))
    fmt = "%-*s  %-*s  %-*s  %s"
    print(fmt % (cw[0], "quantity", cw[1], "target", cw[2], "measured", "verdict"))
    for r in ROWS:
        print(fmt % (cw[0], r["quantity"], cw[1], r["target"], cw[2], r["measured"], r["verdict"]))
    for ph, key, what in (("serial", "alloc_sites", "allocation sites in the pass window"),
                          ("modbus", "alloc_sites", "allocation sites in the pass window"),
                          ("latency", "big_allocations", "allocations of 1 MiB or more"),
                          ("mblat", "big_allocations", "allocations of 1 MiB or more")):
        sites = details.get(ph, {}).get(key, [])
        if sites:
            print("\n%s: %s (%d backtraces):" % (ph, what, sum(e["count"] for e in sites)))
            for e in sites:
                print("  %4d x %s %s bytes" % (e["count"], e["kind"], ",".join(map(str, e["sizes"][:6]))))
                for f in e["stack"]:
                    print("         " + f)
    if jpath:
        with open(jpath, "w") as f:
            json.dump({"commit": run.get("commit"), "dirty_files": run.get("dirty_files"),
                       "rows": ROWS, "details": details}, f, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
