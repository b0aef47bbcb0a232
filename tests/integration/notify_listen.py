"""Stands in for systemd's notify socket: prints every sd_notify datagram,
one assignment per line.  Usage: notify_listen.py SOCKET_PATH"""
import os
import socket
import sys

path = sys.argv[1]
if os.path.exists(path):
    os.unlink(path)
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
print("listening", flush=True)
while True:
    msg = s.recv(4096).decode(errors="replace")
    for line in msg.splitlines():
        print(line, flush=True)
