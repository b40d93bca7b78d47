#!/usr/bin/env python3
"""An RTDE client written from the public protocol description (/work/shared/rtde.md, UR's RTDE
guide), independent of evade's C++ client: Python standard library only (socket, struct).

    rtde_independent_client.py --ursim PATH/evade-ursim --program PATH/evade_control.script

Starts evade-ursim (free-running, ports picked by the system), then checks as a client would:
protocol version 2, controller version, an output recipe with an unknown name (NOT_FOUND), the
real output and input recipes, start, data packages at the requested rate, a second client
asking for the same inputs (IN_USE), the evade program uploaded to the secondary interface and
running, a joint velocity command through the input registers moving the joint that way, mode 2
stopping the program, pause, and a malformed package answered with a text message and a close.
Exit 0 if all hold; 1 with the failed check otherwise.
"""
import argparse
import socket
import struct
import subprocess
import sys
import time

TYPE_SIZES = {"BOOL": ("?", 1), "UINT8": ("B", 1), "UINT32": ("I", 1), "UINT64": ("Q", 1),
              "INT32": ("i", 1), "DOUBLE": ("d", 1), "VECTOR3D": ("d", 3), "VECTOR6D": ("d", 6),
              "VECTOR6INT32": ("i", 6), "VECTOR6UINT32": ("I", 6)}


class Rtde:
    def __init__(self, port):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=5)
        self.s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = b""

    def send(self, ptype, payload=b""):
        self.s.sendall(struct.pack(">HB", 3 + len(payload), ord(ptype)) + payload)

    def recv(self):
        """The next package as (type letter, payload); text messages included."""
        while True:
            if len(self.buf) >= 3:
                size, ptype = struct.unpack(">HB", self.buf[:3])
                if len(self.buf) >= size:
                    pkg, self.buf = self.buf[:size], self.buf[size:]
                    return chr(ptype), pkg[3:]
            chunk = self.s.recv(65536)
            if not chunk:
                raise EOFError("connection closed")
            self.buf += chunk

    def request(self, ptype, payload=b""):
        self.send(ptype, payload)
        while True:
            t, p = self.recv()
            if t == ptype:
                return p
            if t not in ("U", "M"):
                raise AssertionError(f"answer of type {t!r} to {ptype!r}")

    def setup(self, ptype, names, frequency=None):
        payload = (struct.pack(">d", frequency) if frequency is not None else b"") + ",".join(names).encode()
        p = self.request(ptype, payload)
        return p[0], p[1:].decode().split(",")


def unpack_values(types, payload):
    fmt = ">B" + "".join(TYPE_SIZES[t][0] * TYPE_SIZES[t][1] for t in types)
    flat = struct.unpack(fmt, payload)
    out, i = [flat[0]], 1
    for t in types:
        n = TYPE_SIZES[t][1]
        out.append(flat[i] if n == 1 else list(flat[i:i + n]))
        i += n
    return out


def check(cond, what):
    if not cond:
        print(f"FAILED: {what}")
        sys.exit(1)
    print(f"ok: {what}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ursim", required=True)
    ap.add_argument("--program", required=True)
    args = ap.parse_args()
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.bind(("127.0.0.1", 0))  # the perception packets come here (read and ignored)
    sim = subprocess.Popen([args.ursim, "--dataset", "2d", "--seed", "7", "--episodes", "5",
                            "--rtde-port", "0", "--script-port", "0", "--max-wall", "20",
                            "--perception-to", f"127.0.0.1:{udp.getsockname()[1]}", "--quiet"],
                           stdout=subprocess.PIPE, text=True)
    try:
        line = sim.stdout.readline().split()
        rtde_port, script_port = int(line[2]), int(line[4])
        c = Rtde(rtde_port)
        check(c.request("V", struct.pack(">H", 2)) == b"\x01", "protocol version 2 accepted")
        major, minor, bugfix, build = struct.unpack(">4I", c.request("v"))
        check(major >= 5, f"controller version {major}.{minor}.{bugfix}.{build} (e-Series)")
        rid, types = c.setup("O", ["timestamp", "no_such_variable"], 125.0)
        check(types[1] == "NOT_FOUND", f"unknown output is NOT_FOUND (types {types}, id {rid})")
        out_names = ["timestamp", "actual_q", "actual_qd", "robot_mode", "safety_mode", "runtime_state",
                     "output_int_register_24", "output_int_register_25"]
        out_id, out_types = c.setup("O", out_names, 125.0)
        check(out_id != 0 and out_types[:4] == ["DOUBLE", "VECTOR6D", "VECTOR6D", "INT32"],
              f"output recipe {out_id}: {out_types}")
        in_names = [f"input_double_register_{24 + j}" for j in range(6)] + \
                   ["input_int_register_24", "input_int_register_25"]
        in_id, in_types = c.setup("I", in_names)
        check(in_id != 0 and in_types == ["DOUBLE"] * 6 + ["INT32"] * 2, f"input recipe {in_id}: {in_types}")
        other = Rtde(rtde_port)
        other.request("V", struct.pack(">H", 2))
        _, other_types = other.setup("I", ["input_int_register_25"])
        check(other_types == ["IN_USE"], f"second client gets IN_USE ({other_types})")
        other.s.close()
        check(c.request("S") == b"\x01", "start accepted")

        def state():
            while True:
                t, p = c.recv()
                if t == "U":
                    v = unpack_values(out_types, p)
                    check_id = v[0] == out_id
                    if not check_id:
                        raise AssertionError(f"data package of recipe {v[0]}")
                    return dict(zip(out_names, v[1:]))

        stamps = [state()["timestamp"] for _ in range(25)]
        steps = [b - a for a, b in zip(stamps, stamps[1:])]
        check(all(abs(d - 0.008) < 1e-6 for d in steps), f"data at 125 Hz of controller time ({steps[0]:.4f} s)")
        check(state()["robot_mode"] == 7, "robot_mode 7 (running)")

        counter = [0]

        def command(qd, mode):
            counter[0] += 1
            c.send("U", struct.pack(">B6dii", in_id, *qd, counter[0], mode))

        command([0.0] * 6, 0)
        with socket.create_connection(("127.0.0.1", script_port), timeout=5) as s:
            s.sendall(open(args.program, "rb").read())
        t0 = time.time()
        st = state()
        while (st["runtime_state"] != 2 or st["output_int_register_24"] != 1) and time.time() - t0 < 3:
            command([0.0] * 6, 0)
            st = state()
        check(st["runtime_state"] == 2 and st["output_int_register_24"] == 1, "program running")
        for attempt in range(3):  # an episode that ends meanwhile resets the arm: try again
            q0, episode = st["actual_q"][0], st["output_int_register_25"]
            t0 = time.time()
            while time.time() - t0 < 0.4:  # base joint at +0.3 rad/s for 0.4 s: ~0.1 rad
                command([0.3, 0, 0, 0, 0, 0], 1)
                st = state()
            if st["output_int_register_25"] == episode:
                break
        moved = st["actual_q"][0] - q0
        check(0.05 < moved < 0.2, f"base joint moved {moved:+.3f} rad under +0.3 rad/s for 0.4 s")
        command([0.0] * 6, 2)
        t0 = time.time()
        while st["output_int_register_24"] != 2 and time.time() - t0 < 2:
            st = state()
        check(st["output_int_register_24"] == 2 and st["runtime_state"] != 2, "mode 2 stopped the program")
        check(c.request("P") == b"\x01", "pause accepted")

        bad = Rtde(rtde_port)
        bad.s.sendall(b"\x00\x04V\x00")  # protocol version request one byte short
        t, p = bad.recv()
        check(t == "M", "malformed package answered with a text message")
        n = p[0]
        print(f"   text: {p[1:1 + n].decode()!r}")
        try:
            closed = bad.s.recv(1) == b""
        except ConnectionResetError:
            closed = True
        check(closed, "and the connection closed")
    finally:
        sim.kill()
        sim.wait()
    print("independent RTDE client: all checks passed")


if __name__ == "__main__":
    main()
