"""selfcald_answers - the checks the daemon's end-to-end tests share (not a
test itself): the answers saved by save_answers (tests/selfcald-lib.bash)
and the emulator's stats, read from the test's directory; three passes
fused within 3 sigma of the simulated truth (make_passes); one correction,
verified; the pass after it saw b + c.  Each check prints what it compared
and fails with want / got."""
import json

# make_passes's biases: range m, azimuth rad, elevation rad
TRUTH = [12.0, 0.5e-3, -0.3e-3]


class Answers:
    def __init__(self, d):
        self.st = json.load(open(d + "/status.json"))
        self.corr = json.load(open(d + "/corr.json"))["corrections"]
        self.allp = json.load(open(d + "/passes.json"))["passes"]
        self.passes = [p for p in self.allp if p["estimated"]]
        self.emu = dict(l.strip().split("=", 1) for l in open(d + "/emu.stats") if "=" in l)


def fused_three(a):
    """three passes estimated and fused; True when the fused raw bias lies
    within 3 sigma of the truth in every component"""
    print("passes recorded %d, estimated %d" % (len(a.allp), len(a.passes)))
    assert len(a.passes) == 3, a.allp
    f = a.st["fused"]
    ok = True
    assert f["valid"] and f["passes"] == 3, f
    for k in range(3):
        z = (f["raw_bias_m_rad_rad_s"][k] - TRUTH[k]) / f["sigma"][k]
        print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (
            k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], TRUTH[k], z))
        ok &= abs(z) < 3
    return ok


def one_verified(a):
    """exactly one correction, verified, within the absolute limits; its
    new values"""
    assert len(a.corr) == 1 and a.corr[0]["result"] == "verified", a.corr
    c = a.corr[0]["new"]
    print("written and verified:", c)
    assert abs(c[0]) <= 500 and abs(c[1]) <= 20e-3 and abs(c[2]) <= 20e-3
    return c


def saw_b_plus_c(a, c):
    """the last pass, after the write, carried the corrected values"""
    p3 = a.passes[-1]
    # in force = what the unit reported back: c on the wire's grid (1e-6 m,
    # 1e-12 deg = 1.75e-14 rad), so equal within one least significant bit
    inf = p3["corrections_in_force"]
    assert abs(inf[0] - c[0]) <= 1e-6 and abs(inf[1] - c[1]) <= 1.8e-14 and \
        abs(inf[2] - c[2]) <= 1.8e-14, (inf, c)
    for k in (0, 2):
        seen = p3["bias_m_rad_rad"][k]
        print("pass 3 component %d: saw %.6g, want b + c = %.6g (sigma %.3g)" % (
            k, seen, TRUTH[k] + c[k], p3["sigma_m_rad_rad"][k]))
        assert abs(seen - (TRUTH[k] + c[k])) < 3 * p3["sigma_m_rad_rad"][k], (k, seen)
