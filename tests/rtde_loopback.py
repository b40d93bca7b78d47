#!/usr/bin/env python3
"""evade-ur + evade-ursim on loopback (issue 19): ports picked by the system, both processes
started and stopped here. Standard library only.

    rtde_loopback.py --bin BUILD/bin --source SRC SCENARIO [--episodes N] [--seconds S] [--rt]

Scenarios (each exits 0 when its checks hold, 1 naming the failed check):
  lockstep       N lockstep episodes equal `evade eval --controller firmware:...` episode for episode
  freerun        free-running at 500 Hz for S seconds: cycles, episodes, cycle-time statistics
  kill-server    evade-ursim killed mid-episode: evade-ur stops within the watchdog time, exit 3
  kill-client    evade-ur killed mid-episode: the program's watchdog stops the arm in time
  ctrl-c         SIGINT to evade-ur: controlled stop (the program's stopj), exit 0
  bad-udp        a malformed perception packet: evade-ur stops the robot naming the field, exit 3
  stale-udp      the perception stream stops: evade-ur stops naming the stale stream, exit 3
  protective-stop  the simulated safety system stops the robot: evade-ur ends naming it, exit 3
  in-use         a second evade-ur against the same robot: refused with IN_USE, exit 2
  refusals       unreachable robot, a model that is not the firmware's: exit 2 with the reason
"""
import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

MODEL = "models/policy.safetensors"
APF = "models/apf_combined.json"
WATCHDOG_S = 0.1  # EVADE_WATCHDOG_HZ = 10 in firmware/ur/evade_control.script


def check(cond, what):
    if not cond:
        print(f"FAILED: {what}", flush=True)
        sys.exit(1)
    print(f"ok: {what}", flush=True)


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Loopback:
    def __init__(self, args, tmp, ursim_args, episodes, lockstep=False, dataset="2d", seed=1000000000):
        self.args, self.tmp = args, tmp
        self.udp = free_udp_port()
        self.sim_json = os.path.join(tmp, "ursim.json")
        cmd = [os.path.join(args.bin, "evade-ursim"), "--dataset", dataset, "--seed", str(seed),
               "--episodes", str(episodes), "--rtde-port", "0", "--script-port", "0",
               "--perception-to", f"127.0.0.1:{self.udp}", "--json", self.sim_json]
        cmd += [] if args.verbose else ["--quiet"]
        cmd += ["--lockstep"] if lockstep else []
        self.rt = ["chrt", "-f", "40"] if args.rt else []  # SCHED_FIFO, as a real set-up runs
        cmd = self.rt + cmd
        self.sim = subprocess.Popen(cmd + ursim_args, stdout=subprocess.PIPE,
                                    stderr=None if args.verbose else subprocess.PIPE, text=True)
        words = self.sim.stdout.readline().split()
        check(len(words) == 5, f"evade-ursim listening ({' '.join(words)})")
        self.rtde_port, self.script_port = int(words[2]), int(words[4])
        self.ur = None

    def ur_cmd(self, extra=(), model=MODEL):
        src = self.args.source
        return [os.path.join(self.args.bin, "evade-ur"), "run", "--robot", "127.0.0.1",
                "--rtde-port", str(self.rtde_port), "--script-port", str(self.script_port),
                "--model", os.path.join(src, model), "--apf", os.path.join(src, APF),
                "--program", self.args.program or os.path.join(src, "firmware/ur/evade_control.script"),
                "--target", "sim", "--obstacle", f"udp:{self.udp}"] + list(extra)

    def start_ur(self, extra=()):
        self.stats = os.path.join(self.tmp, "ur_stats.json")
        self.log = os.path.join(self.tmp, "ur_cycles.csv")
        self.ur = subprocess.Popen(self.rt + self.ur_cmd(["--stats-json", self.stats, "--log", self.log] + list(extra)),
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        return self.ur

    def wait_cycles(self, n, timeout=20):
        """Waits until evade-ur has logged n cycles (its CSV is written as it runs)."""
        t0 = time.time()
        while time.time() - t0 < timeout:
            try:
                with open(self.log + ".tmp") as f:
                    if sum(1 for _ in f) > n:
                        return True
            except FileNotFoundError:
                pass
            time.sleep(0.05)
        return False

    def finish(self, timeout=60):
        out = {}
        for name, p in (("ur", self.ur), ("sim", self.sim)):
            if p is None:
                continue
            try:
                so, se = p.communicate(timeout=timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                so, se = p.communicate()
            out[name] = (p.returncode, se)
        return out


def lockstep(args, tmp):
    n = args.episodes
    # Both sides get the same supervisor obstacle watchdog (a camera's measurements are 40-73 ms
    # old: at 0.06 s the supervisor acts on part of the cycles, so the outcomes depend on every
    # measurement's stamp reaching the firmware as in the host SIL).
    age = args.obstacle_age
    lb = Loopback(args, tmp, ["--perception", args.perception], n, lockstep=True,
                  dataset=args.dataset, seed=args.seed)
    lb.start_ur((["--obstacle-age", age] if age else []) + args.ur_args.split())
    res = lb.finish(timeout=30 + 2 * n)
    check(res["ur"][0] == 0, f"evade-ur finished (exit {res['ur'][0]}: {res['ur'][1].strip()[-200:]})")
    check(res["sim"][0] == 0, f"evade-ursim ran {n} episodes (exit {res['sim'][0]})")
    ref = os.path.join(tmp, "eval.json")
    subprocess.run([os.path.join(args.bin, "evade"), "eval", "--controller",
                    f"firmware:{os.path.join(args.source, MODEL)},{os.path.join(args.source, APF)}"
                    + (f",obstacle_age={age}" if age else ""), "--perception", args.perception,
                    "--dataset", args.dataset, "--seed-base", str(args.seed), "--seeds", "1",
                    "--episodes", str(n), "--threads", "1", "--json", ref],
                   check=True, stdout=subprocess.DEVNULL)
    a = json.load(open(lb.sim_json))["episodes"]
    b = json.load(open(ref))["episodes"]
    check(len(a) == n and len(b) == n, f"{n} episodes each")
    keys = ("index", "outcome", "type", "steps", "min_clearance", "return")
    same = sum(all(x[k] == y[k] for k in keys) for x, y in zip(a, b))
    for x, y in zip(a, b):
        if not all(x[k] == y[k] for k in keys):
            print(f"  differs: episode {x['index']}: ursim {x['outcome']} {x['steps']} steps, "
                  f"eval {y['outcome']} {y['steps']} steps")
    outcomes = {}
    for x in a:
        outcomes[x["outcome"]] = outcomes.get(x["outcome"], 0) + 1
    print(f"lockstep agreement ({args.perception} perception): {same} of {n} episodes identical "
          f"(outcome, steps, min clearance, return bit for bit); outcomes {outcomes}")
    check(same == n, "every episode identical to the host SIL")


def freerun(args, tmp):
    # More episodes than fit: the run ends at --max-time, not when the episodes run out.
    lb = Loopback(args, tmp, ["--max-wall", str(args.seconds + 5), "--exit-on-disconnect"], 100000)
    lb.start_ur(["--max-time", str(args.seconds)] + args.ur_args.split())
    res = lb.finish(timeout=args.seconds + 30)
    # The figures first, whatever the outcome (the long run is a documented measurement).
    st = json.load(open(lb.stats)) if os.path.exists(lb.stats) else None
    sim = json.load(open(lb.sim_json)) if os.path.exists(lb.sim_json) else None
    if st and sim:
        print(f"free-running {args.seconds} s: {st['cycles']} cycles, {sim['episodes_completed']} episodes "
              f"completed ({sim['summary']['success']['mean']:.1f} % success); period deviation from 10 ms: "
              f"mean {st['period_dev_mean_us']:.1f} us, sd {st['period_dev_sd_us']:.1f} us, "
              f"max {st['period_dev_max_us']:.1f} us; state-to-command latency mean {st['latency_mean_us']:.0f} us, "
              f"p99 <= {st['latency_p99_us']:.0f} us, max {st['latency_max_us']} us; deadline "
              f"({st['deadline_us']} us) misses {st['deadline_misses']}; skipped periods {st['skipped_periods']}; "
              f"compute max {st['compute_max_us']} us; ursim ticks {sim['ursim']['ticks']}, late > 1 ms "
              f"{sim['ursim']['late_ticks_over_1ms']}, max lateness {1e3 * sim['ursim']['max_tick_lateness_s']:.2f} ms "
              f"(longest serve {1e3 * sim['ursim']['max_serve_s']:.2f}, episode start "
              f"{1e3 * sim['ursim']['max_start_episode_s']:.2f}, step {1e3 * sim['ursim']['max_step_s']:.2f}, "
              f"publish {1e3 * sim['ursim']['max_publish_s']:.2f} ms); "
              f"stop: {st['stop_reason']}", flush=True)
    check(res["ur"][0] == 0 and "--max-time reached" in res["ur"][1],
          f"evade-ur ran {args.seconds} s (exit {res['ur'][0]}: {res['ur'][1].strip()[-300:]})")
    # Mechanism, not performance (that is the documented 10-minute run): the cycle ran at about
    # 100 Hz of controller time and episodes ended with the benchmark's outcomes. On a loaded
    # machine evade-ursim can fall behind and deliver several states at once; the client then
    # runs one cycle on the newest and counts the periods it skipped.
    covered = st["cycles"] + st["skipped_periods"]
    check(covered >= 80 * args.seconds,
          f"{st['cycles']} cycles + {st['skipped_periods']} skipped periods in {args.seconds} s (>= 80 Hz)")
    check(st["cycles"] >= 25 * args.seconds, f"{st['cycles']} cycles (>= 25 Hz)")
    check(sim["episodes_completed"] >= 1, "at least one episode completed")
    check(all(e["outcome"] != "running" for e in sim["episodes"]), "episodes have outcomes")


def kill_server(args, tmp):
    lb = Loopback(args, tmp, [], 50)
    ur = lb.start_ur()
    check(lb.wait_cycles(50), "evade-ur cycling")
    lb.sim.kill()
    t0 = time.time()
    ur.wait(timeout=10)
    dt = time.time() - t0
    err = ur.stderr.read()
    check(ur.returncode == 3, f"evade-ur exit 3 (got {ur.returncode})")
    check("lost connection" in err, f"it says why: {err.strip().splitlines()[-1]}")
    check(dt < WATCHDOG_S + 0.4, f"evade-ur stopped commanding {dt * 1e3:.0f} ms after the server died "
          f"(its state timeout 100 ms; the robot's own watchdog {WATCHDOG_S * 1e3:.0f} ms)")
    lb.sim.wait()


def kill_client(args, tmp):
    lb = Loopback(args, tmp, ["--max-wall", "6"], 50)
    ur = lb.start_ur()
    check(lb.wait_cycles(50), "evade-ur cycling")
    ur.kill()
    ur.wait()
    lb.sim.wait(timeout=20)
    stops = json.load(open(lb.sim_json))["ursim"]["program_stops"]
    check(len(stops) >= 1 and stops[0]["reason"] == "watchdog", f"program stopped by the watchdog ({stops})")
    s = stops[0]
    check(s["wall_since_input_s"] <= WATCHDOG_S + 0.05,
          f"stopped {s['wall_since_input_s'] * 1e3:.0f} ms after the last input (watchdog {WATCHDOG_S * 1e3:.0f} ms)")
    # From full speed (pi rad/s) at 40 rad/s^2 a joint needs pi / 40 = 79 ms to stand still.
    check(0 <= s["sim_to_standstill_s"] <= 0.1,  # standstill: at the action-noise floor
          f"the arm stood still {s['sim_to_standstill_s'] * 1e3:.0f} ms of simulated time after the stop")


def ctrl_c(args, tmp):
    lb = Loopback(args, tmp, ["--exit-on-disconnect"], 50)
    ur = lb.start_ur()
    check(lb.wait_cycles(50), "evade-ur cycling")
    ur.send_signal(signal.SIGINT)
    res = lb.finish(timeout=20)
    check(res["ur"][0] == 0, f"evade-ur exit 0 after Ctrl-C ({res['ur'][1].strip().splitlines()[-1]})")
    check("controlled stop done" in res["ur"][1], "controlled stop done")
    stops = json.load(open(lb.sim_json))["ursim"]["program_stops"]
    check(stops and stops[0]["reason"] == "stopj", f"the program ended in stopj ({stops})")


def bad_udp(args, tmp):
    lb = Loopback(args, tmp, ["--exit-on-disconnect"], 50)
    ur = lb.start_ur()
    check(lb.wait_cycles(30), "evade-ur cycling")
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    packet = bytearray(b"EVOB" + b"\x00\x01\x00\x38" + b"\x00" * 48)
    packet[12:16] = b"\x00\x00\x00\x01"
    packet[48:56] = b"\xbf\xf0" + b"\x00" * 6  # radius -1 m
    s.sendto(bytes(packet), ("127.0.0.1", lb.udp))
    res = lb.finish(timeout=20)
    check(res["ur"][0] == 3, f"evade-ur exit 3 (got {res['ur'][0]})")
    check("radius: -1 m" in res["ur"][1] and "byte offset 48" in res["ur"][1],
          f"names the field: {res['ur'][1].strip().splitlines()[-1]}")
    stops = json.load(open(lb.sim_json))["ursim"]["program_stops"]
    check(stops and stops[0]["reason"] == "stopj", f"the robot was stopped by the program ({stops})")


def stale_udp(args, tmp):
    # The perception stream stops: evade-ur listens on a port of its own that a relay here feeds
    # with the first 150 packets of evade-ursim's, then nothing.
    lb = Loopback(args, tmp, ["--exit-on-disconnect"], 50)
    relay = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    relay.bind(("127.0.0.1", lb.udp))
    relay.settimeout(5)
    target = free_udp_port()
    lb.udp_real, lb.udp = lb.udp, target
    ur = lb.start_ur()
    forwarded = 0
    t0 = time.time()
    while time.time() - t0 < 10 and forwarded < 150:
        data = relay.recv(512)
        relay.sendto(data, ("127.0.0.1", target))
        forwarded += 1
    # ... then nothing more reaches evade-ur.
    res = lb.finish(timeout=20)
    check(res["ur"][0] == 3, f"evade-ur exit 3 (got {res['ur'][0]})")
    check("stale obstacle stream" in res["ur"][1], f"says why: {res['ur'][1].strip().splitlines()[-1]}")


def protective_stop(args, tmp):
    lb = Loopback(args, tmp, ["--exit-on-disconnect", "--protective-stop-after", "1.0"], 50)
    lb.start_ur()
    res = lb.finish(timeout=20)
    check(res["ur"][0] == 3, f"evade-ur exit 3 (got {res['ur'][0]})")
    check("safety_mode 3" in res["ur"][1], f"says why: {res['ur'][1].strip().splitlines()[-1]}")
    stops = json.load(open(lb.sim_json))["ursim"]["program_stops"]
    check(stops and stops[0]["reason"] == "protective stop", f"the robot's own stop ({stops})")


def in_use(args, tmp):
    lb = Loopback(args, tmp, ["--exit-on-disconnect"], 50)
    lb.start_ur()
    check(lb.wait_cycles(20), "first evade-ur cycling")
    second = subprocess.run(lb.ur_cmd() [:-1] + [f"udp:{free_udp_port()}"], capture_output=True,
                            text=True, timeout=20)
    check(second.returncode == 2, f"second evade-ur exit 2 (got {second.returncode})")
    check("IN_USE" in second.stderr, f"names IN_USE: {second.stderr.strip().splitlines()[-1]}")
    lb.ur.send_signal(signal.SIGINT)
    lb.finish(timeout=20)


def refusals(args, tmp):
    lb = Loopback(args, tmp, [], 1)
    lb.sim.kill()
    lb.sim.wait()
    r = subprocess.run(lb.ur_cmd(), capture_output=True, text=True, timeout=20)
    check(r.returncode == 2 and f"cannot connect to 127.0.0.1:{lb.rtde_port}" in r.stderr,
          f"unreachable robot: exit {r.returncode}: {r.stderr.strip()}")
    model = os.path.join(tmp, "other.safetensors")
    subprocess.run([os.path.join(args.bin, "evade-model"), "random", "--layout", "rich", "--hidden", "4",
                    "--seed", "3", "--out", model], check=True, stdout=subprocess.DEVNULL)
    r = subprocess.run(lb.ur_cmd(model=model), capture_output=True, text=True, timeout=20)
    check(r.returncode == 2 and "content hash" in r.stderr,
          f"model not the firmware's: exit {r.returncode}: {r.stderr.strip()[:160]}")
    r = subprocess.run(lb.ur_cmd()[:-1] + ["tcp:5"], capture_output=True, text=True, timeout=20)
    check(r.returncode == 2 and "udp:PORT" in r.stderr, f"bad --obstacle: {r.stderr.strip()}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("scenario")
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=4)
    ap.add_argument("--dataset", default="2d")
    ap.add_argument("--perception", default="ideal",
                    help="lockstep: evade-ursim's perception profile (evade eval --perception)")
    ap.add_argument("--obstacle-age", default="",
                    help="lockstep: the supervisor's obstacle watchdog [s] on both sides")
    ap.add_argument("--seed", type=int, default=1000000000)
    ap.add_argument("--verbose", action="store_true", help="evade-ursim's messages on stderr")
    ap.add_argument("--program", help="another URScript program (e.g. a slower watchdog)")
    ap.add_argument("--ur-args", default="", help="more evade-ur options, space-separated")
    ap.add_argument("--rt", action="store_true",
                    help="run both processes under SCHED_FIFO (chrt -f 40; needs root)")
    args = ap.parse_args()
    scenarios = {"lockstep": lockstep, "freerun": freerun, "kill-server": kill_server,
                 "kill-client": kill_client, "ctrl-c": ctrl_c, "bad-udp": bad_udp,
                 "stale-udp": stale_udp, "protective-stop": protective_stop, "in-use": in_use, "refusals": refusals}
    with tempfile.TemporaryDirectory(dir=os.environ.get("TEST_TMPDIR")) as tmp:
        scenarios[args.scenario](args, tmp)


if __name__ == "__main__":
    main()
