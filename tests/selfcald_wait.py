"""selfcald_wait - wait for an event of a daemon end-to-end test (not a
test itself; called by wait_for / wait_emu in tests/selfcald-lib.bash).

  python3 selfcald_wait.py --secs S --what TEXT [--ctl 'CMD ARGS'] [--pid PID]
                           [--emu-stats FILE] EXPR

Evaluates the Python expression EXPR every 50 ms until it is true (exit 0)
or S seconds have passed (exit 1), or the process PID (the daemon) has
died (exit 2).  EXPR may use
  s   the daemon's `selfcalctl --json status` (parsed),
  p   the list of `selfcalctl --json passes`,
  e   the emulator's live stats (--emu-stats: key=value lines, numbers),
  lines(PATH, PREFIX)  the lines of a file starting with PREFIX (0 if none),
each fetched only when EXPR names it.  One Python process for the whole
wait: polling every 50 ms costs a selfcalctl call, not a Python start-up
(which at 10 per second cost a good part of a core on a busy machine).
On failure the last values seen are printed."""
import argparse
import json
import os
import shlex
import subprocess
import sys
import time


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (dead, not yet reaped by the test's shell) is dead
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def ctl_json(cmd, what, timeout):
    try:
        r = subprocess.run(cmd + ["--json", what], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, timeout=timeout)
        return json.loads(r.stdout) if r.returncode == 0 else None
    except (subprocess.TimeoutExpired, ValueError):
        return None


def emu_stats(path):
    d = {}
    try:
        with open(path) as f:
            for line in f:
                if "=" in line:
                    k, v = line.strip().split("=", 1)
                    try:
                        d[k] = int(v)
                    except ValueError:
                        d[k] = float(v) if v.replace(".", "", 1).isdigit() else v
    except OSError:
        return None
    return d


def lines(path, prefix=""):
    try:
        with open(path) as f:
            return sum(1 for line in f if line.startswith(prefix))
    except OSError:
        return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--secs", type=float, required=True)
    ap.add_argument("--what", default="the condition")
    ap.add_argument("--ctl")
    ap.add_argument("--pid", type=int)
    ap.add_argument("--emu-stats")
    ap.add_argument("expr")
    a = ap.parse_args()
    code = compile(a.expr, "<condition>", "eval")
    names = set(code.co_names)
    ctl = shlex.split(a.ctl) if a.ctl else None
    end = time.monotonic() + a.secs
    env = {"s": None, "p": None, "e": None}
    err = None
    while True:
        if "s" in names and ctl:
            env["s"] = ctl_json(ctl, "status", 10)
        if "p" in names and ctl:
            j = ctl_json(ctl, "passes", 10)
            env["p"] = j["passes"] if j else None
        if "e" in names and a.emu_stats:
            env["e"] = emu_stats(a.emu_stats)
        try:
            if eval(code, {"lines": lines, "__builtins__": __builtins__}, dict(env)):
                return 0
            err = None
        except Exception as x:  # a value not there yet (no answer, no file)
            err = x
        if a.pid and not alive(a.pid):
            print("selfcald died while waiting for %s" % a.what)
            return 2
        if time.monotonic() > end:
            print("%s: not within %g s (%s)" % (a.what, a.secs, a.expr))
            if err is not None:
                print("last evaluation: %r" % (err,))
            if env["e"] is not None:
                print("emulator:", {k: v for k, v in env["e"].items() if v})
            if env["s"] is not None:
                st = env["s"]
                print("daemon: units %s, pass %s, faults %s" % (
                    st.get("units"), st.get("pass"),
                    {k: v for k, v in st.get("faults", {}).items() if v}))
            return 1
        time.sleep(0.05)


if __name__ == "__main__":
    sys.exit(main())
