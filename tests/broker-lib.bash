# broker-lib.bash - sourced by the network tests (not a test itself): a
# Mosquitto broker of the test's own, on 127.0.0.1 at a free port, with a
# password file and the ACL of docs/net-schema.md (each radar writes only
# under its own topics and reads only its own corrections; the solver,
# user netd, reads everything and writes the corrections), its database in
# the test's directory so that a restarted broker keeps what it had.
#
#   broker_conf DIR USER:PASSWORD...   DIR/passwd (mosquitto_passwd),
#       DIR/USER.pw (USER:PASSWORD, mode 600: a client's password file),
#       DIR/acl, DIR/db, DIR/mosquitto.conf; BROKER_PORT the free port.
#       BROKER_LOG_INFO=1 also logs the broker's information lines.
#   broker_start       the broker in the background (BROKER_PID), back
#       when it accepts connections; its stderr in DIR/mosquitto.log
#   broker_stop [SIG]  the broker stopped by its pid (SIGTERM by default)
#
#   broker_need        NETD (selfcal-netd of the build B) and MOSQ (the
#       mosquitto binary) set; exit 77 (skipped) without either or
#       mosquitto_passwd
#   wait_log FILE TEXT SECONDS   until FILE holds TEXT (a fixed string);
#       SECONDS x DL (selfcald-lib.bash), 1 when it never does
#
# Needs fail and SELFCAL_TESTS_DIR (tests/wait_port.py).
BROKER_DIR=
BROKER_PORT=
BROKER_PID=

broker_conf() {
  local u first=1
  BROKER_DIR=$1
  shift
  chmod 755 "$BROKER_DIR"
  for u in "$@"; do
    if [ $first = 1 ]; then
      mosquitto_passwd -b -c "$BROKER_DIR/passwd" "${u%%:*}" "${u#*:}" >/dev/null 2>&1 ||
        fail "mosquitto_passwd"
      first=0
    else
      mosquitto_passwd -b "$BROKER_DIR/passwd" "${u%%:*}" "${u#*:}" >/dev/null 2>&1 ||
        fail "mosquitto_passwd"
    fi
    echo "$u" >"$BROKER_DIR/${u%%:*}.pw"
    chmod 600 "$BROKER_DIR/${u%%:*}.pw"
  done
  chmod 644 "$BROKER_DIR/passwd"
  cat >"$BROKER_DIR/acl" <<'EOF'
pattern write selfcal/v1/%u/desc
pattern write selfcal/v1/%u/pass/#
pattern read selfcal/v1/%u/corr
user netd
topic read selfcal/v1/#
topic write selfcal/v1/+/corr
EOF
  chmod 644 "$BROKER_DIR/acl"
  # the database: a broker started as root runs as its own user
  mkdir -p "$BROKER_DIR/db"
  chmod 777 "$BROKER_DIR/db"
  # persistence with autosave_interval 1: the database (the solver's
  # persistent session, the messages queued for it) saved every second,
  # so that a broker killed and restarted keeps them, as a deployment's
  # must (docs/net-schema.md, "The broker"); only a clean stop saves it
  # otherwise
  BROKER_PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  cat >"$BROKER_DIR/mosquitto.conf" <<EOF
listener $BROKER_PORT 127.0.0.1
allow_anonymous false
password_file $BROKER_DIR/passwd
acl_file $BROKER_DIR/acl
persistence true
persistence_location $BROKER_DIR/db/
autosave_interval 1
log_dest stderr
log_type error
log_type warning
log_type notice
EOF
  [ -z "${BROKER_LOG_INFO:-}" ] || echo "log_type information" >>"$BROKER_DIR/mosquitto.conf"
}

broker_start() {
  "$MOSQ" -c "$BROKER_DIR/mosquitto.conf" 2>>"$BROKER_DIR/mosquitto.log" &
  BROKER_PID=$!
  python3 -B "$SELFCAL_TESTS_DIR/wait_port.py" "$BROKER_PORT" "$BROKER_PID" ||
    fail "the broker did not accept connections: $(tail -3 "$BROKER_DIR/mosquitto.log")"
}

broker_stop() {
  [ -n "$BROKER_PID" ] || return 0
  kill "-${1:-TERM}" "$BROKER_PID" 2>/dev/null
  wait "$BROKER_PID" 2>/dev/null
  BROKER_PID=
}

broker_need() {
  local t
  NETD="$B/tools/selfcal-netd"
  [ -x "$NETD" ] || { echo "no selfcal-netd in this build"; exit 77; }
  MOSQ=$(command -v mosquitto || echo /usr/sbin/mosquitto)
  for t in "$MOSQ" mosquitto_passwd; do
    command -v "$t" >/dev/null || [ -x "$t" ] || { echo "no $t"; exit 77; }
  done
}

wait_log() {
  local i
  for ((i = 0; i < $3 * ${DL:-1} * 10; i++)); do
    grep -qF -- "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}
