#!/usr/bin/env python3
"""wait_port.py PORT PID - wait (up to 10 s) until a server started by a
test accepts TCP connections on 127.0.0.1:PORT; exit 0 then, 1 if process
PID has gone or the time is up.  Not a test: the broker tests' helper."""
import os
import socket
import sys
import time

port, pid = int(sys.argv[1]), int(sys.argv[2])
for _ in range(100):
    try:
        os.kill(pid, 0)
    except OSError:
        sys.exit(1)
    try:
        socket.create_connection(("127.0.0.1", port), 0.2).close()
        sys.exit(0)
    except OSError:
        time.sleep(0.1)
sys.exit(1)
