#!/usr/bin/env bash
# sh_netd_tls.sh - selfcal-netd through Mosquitto with TLS and client
# certificates (docs/net-schema.md, Security).  A CA made here signs the
# broker's certificate (127.0.0.1) and radar A's; another CA signs a
# second "A" certificate.  The broker (127.0.0.1, a free port, started and
# stopped by its pid) requires a client certificate and takes its common
# name as the user name, with the ACL that lets a radar write only under
# its own topic:
#  - A's publisher with its certificate: connected, every message
#    acknowledged (exit 0);
#  - the same with the other CA's certificate: refused (exit 3, the TLS
#    failure logged by the client, the broker logs it too);
#  - without a client certificate: refused (exit 3);
#  - a CA that does not sign the broker's certificate: refused (exit 3,
#    "certificate verify failed");
#  - selfcald ([net] cafile, certfile, keyfile) replaying a pass as radar
#    A: with A's certificate connected and acknowledged; with the other
#    CA's not connected, the failure in its status (net.last_error) and
#    log, its record queued, the daemon answering.
# Skipped (77) without mosquitto or openssl.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
TESTS=$(cd "$(dirname "$0")" && pwd)
N="$SELFCAL_BINARY_DIR/tools/selfcal-netd"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
[ -x "$N" ] || { echo "no selfcal-netd in this build"; exit 77; }
MOSQ=$(command -v mosquitto || echo /usr/sbin/mosquitto)
for t in "$MOSQ" openssl python3; do
    command -v "$t" >/dev/null || [ -x "$t" ] || { echo "no $t"; exit 77; }
done
tmp=$(mktemp -d)
mq=""
dpid=""
cleanup() {
    [ -n "$dpid" ] && kill "$dpid" 2>/dev/null && wait "$dpid" 2>/dev/null
    [ -n "$mq" ] && kill "$mq" 2>/dev/null && wait "$mq" 2>/dev/null
    rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t_begin=$(date +%s.%N)
cd "$tmp" || exit 1
chmod 755 "$tmp"

# ca NAME: a self-signed CA; cert CA NAME CN [SAN]: a key and a certificate
ssl() { openssl "$@" >/dev/null 2>&1 || fail "openssl $1"; }
ca() {
    ssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 \
        -subj "/CN=$1" -keyout "$1.key" -out "$1.pem"
}
cert() {
    local ext=""
    ssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj "/CN=$3" \
        -keyout "$2.key" -out "$2.csr"
    [ -n "${4:-}" ] && printf 'subjectAltName=%s\n' "$4" >"$2.ext" && ext="-extfile $2.ext"
    # shellcheck disable=SC2086
    ssl x509 -req -in "$2.csr" -CA "$1.pem" -CAkey "$1.key" -CAcreateserial -days 2 \
        -out "$2.pem" $ext
}
ca ca
ca rogue
cert ca server 127.0.0.1 IP:127.0.0.1
cert ca A A
cert rogue A-rogue A
chmod 644 ./*.key ./*.pem

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
cat >acl <<'EOF'
pattern write selfcal/v1/%u/desc
pattern write selfcal/v1/%u/pass/#
pattern read selfcal/v1/%u/corr
EOF
cat >mosquitto.conf <<EOF
listener $port 127.0.0.1
cafile $tmp/ca.pem
certfile $tmp/server.pem
keyfile $tmp/server.key
require_certificate true
use_identity_as_username true
acl_file $tmp/acl
persistence false
log_dest stderr
log_type error
log_type warning
log_type notice
log_type information
EOF
"$MOSQ" -c mosquitto.conf 2>mosquitto.log &
mq=$!
python3 -B "$TESTS/wait_port.py" "$port" "$mq" || fail "the broker did not accept connections: $(tail -3 mosquitto.log)"

"$S" --station 40,116,50 --elements 7178137,0.001,98,346.09502,90,287.574175 \
     --epoch 2026-03-01T04:00:00Z --span 900 --sigma 5,0.14,0.14 --rate 2 -o a.csv 2>/dev/null ||
    fail "sim"
P=(--publish --port "$port" --radar A=40,116,50 --terms zero --normal-points 5,0 a.csv@A@s1)
"$N" "${P[@]}" --cafile ca.pem --cert A.pem --key A.key 2>good.log ||
    fail "A with its certificate: exit $?: $(tail -3 good.log)"
grep -q "2 messages published and acknowledged" good.log || fail "not acknowledged: $(cat good.log)"

"$N" "${P[@]}" --cafile ca.pem --cert A-rogue.pem --key A-rogue.key --client-id rogue 2>rogue.log
rc=$?
[ "$rc" -eq 3 ] || fail "the other CA's certificate: exit $rc, want 3: $(tail -3 rogue.log)"
grep -qE "TLS handshake failed|OpenSSL Error" rogue.log || fail "the refusal not logged: $(cat rogue.log)"
python3 - <<'PY' || fail "the broker did not log the refused certificate: $(tail -5 mosquitto.log)"
import sys, time
for _ in range(30):
    if "certificate" in open("mosquitto.log").read().lower() or "ssl" in open("mosquitto.log").read().lower():
        sys.exit(0)
    time.sleep(0.1)
sys.exit(1)
PY

"$N" "${P[@]}" --cafile ca.pem --client-id nocert 2>nocert.log
rc=$?
[ "$rc" -eq 3 ] || fail "no client certificate: exit $rc, want 3: $(tail -3 nocert.log)"

"$N" "${P[@]}" --cafile rogue.pem --cert A.pem --key A.key --client-id wrongca 2>wrongca.log
rc=$?
[ "$rc" -eq 3 ] || fail "a CA that did not sign the broker's: exit $rc, want 3: $(tail -3 wrongca.log)"
grep -qi "certificate verify failed" wrongca.log || fail "no verification failure: $(cat wrongca.log)"

# --- selfcald with [net] over TLS: its certificate connects, the other CA's
# is refused (logged, in its status), the daemon's loop going on ----------------
CTL_BIN="$SELFCAL_BINARY_DIR/tools/selfcalctl"
# daemon_tls NAME CERT: selfcald replaying a.csv with [net] through TLS as
# radar A with CERT.pem / CERT.key; its pid in dpid, its socket NAME.sock
daemon_tls() {
    mkdir -p "$1.state"
    cat >"$1.conf" <<CONF
[daemon]
state_dir = $tmp/$1.state
control_socket = $tmp/$1.sock
[station]
lat_deg = 40
lon_deg = 116
h_m = 50
[writeback]
mode = propose
[corrections]
backend = file
file = $tmp/$1.state/unit-corr.txt
[net]
enable = yes
host = 127.0.0.1
port = $port
radar_id = A
client_id = selfcald-$1
cafile = $tmp/ca.pem
certfile = $tmp/$2.pem
keyfile = $tmp/$2.key
CONF
    "$SELFCAL_BINARY_DIR/daemon/selfcald" --stderr --config "$1.conf" --replay a.csv --stay \
        2>"$1.log" &
    dpid=$!
}
# net_wait SOCK PYEXPR: until the daemon's status net (n) satisfies PYEXPR
net_wait() {
    python3 - "$CTL_BIN" "$tmp/$1" "$2" <<'PY'
import json, subprocess, sys, time
n = None
for _ in range(300):
    r = subprocess.run([sys.argv[1], "--socket", sys.argv[2], "--json", "status"],
                       stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    if r.returncode == 0:
        n = json.loads(r.stdout)["net"]
        if eval(sys.argv[3]):
            print(json.dumps(n))
            sys.exit(0)
    time.sleep(0.1)
print("last status: %s" % (json.dumps(n) if r.returncode == 0 else "none"), file=sys.stderr)
sys.exit(1)
PY
}
if [ ! -x "$SELFCAL_BINARY_DIR/daemon/selfcald" ]; then
    echo "sh_netd_tls: no selfcald in this build: its TLS part not run"
else
daemon_tls dgood A
net_wait dgood.sock 'n["connected"] and n["acked"] >= 1' >dgood.net ||
    fail "selfcald with its certificate did not connect: $(tail -5 dgood.log)"
kill "$dpid"; wait "$dpid" || fail "selfcald (good certificate) exit status $?"
dpid=""
daemon_tls drogue A-rogue
net_wait drogue.sock 'not n["connected"] and ("TLS handshake failed" in n["last_error"] or "OpenSSL" in n["last_error"]) and n["queued"] >= 1' >drogue.net ||
    fail "selfcald with the other CA's certificate: not refused: $(tail -5 drogue.log)"
grep -qE "net: .*(TLS handshake failed|OpenSSL)" drogue.log || fail "the refusal not in selfcald's log: $(tail -5 drogue.log)"
"$CTL_BIN" --socket "$tmp/drogue.sock" status >/dev/null || fail "the refused daemon does not answer"
kill "$dpid"; wait "$dpid" || fail "selfcald (rogue certificate) exit status $?"
dpid=""
echo "sh_netd_tls: selfcald with its certificate: $(cat dgood.net)"
echo "sh_netd_tls: selfcald with the other CA's: $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["last_error"])' drogue.net)"
fi

kill "$mq"
wait "$mq" 2>/dev/null
mq=""
echo "sh_netd_tls: the other CA's certificate: $(grep -m1 -E 'TLS|OpenSSL' rogue.log)"
echo "sh_netd_tls: the broker: $(grep -m1 -iE 'certificate|ssl' mosquitto.log)"
echo "sh_netd_tls: no certificate: $(grep -m1 -E 'TLS|OpenSSL|refused' nocert.log)"
echo "sh_netd_tls: the wrong CA: $(grep -m1 -iE 'verify|TLS' wrongca.log)"
echo "sh_netd_tls: $(python3 -c "print('%.1f' % ($(date +%s.%N) - $t_begin))") s"
