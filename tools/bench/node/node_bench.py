#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Benchmark of earshot-node: start-up time and loop period jitter at 50 Hz while a peer
publishes odom and cmd_vel_in at 50 Hz, over DDS on the loopback interface.

    tools/bench/node/node_bench.py --bin build/host-release/bin [--seconds 20] [--runs 3] [--load N]

Starts `earshot-node --config examples/node.toml` (for the run's seconds plus 2, so that it sees
the peer's whole run) and, once it reports running, `earshot_fake_robot` (a planner that drives
straight ahead, blind to obstacles, and a robot that follows the filtered cmd_vel) for the run's
seconds, and prints the figures. Start-up is from starting the node's process to its "running"
line: config and site read, DDS participant, topics, readers and writers created, threads
started. --load N runs N CPU-bound processes beside them for the whole run. The example config
asks for SCHED_FIFO, which needs root (or CAP_SYS_NICE / an rtprio limit); without it the node
says so and runs at normal priority. It never fails on timing: it prints what it measured.
Every process is stopped and every file it wrote is removed before it exits.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LOOPBACK = ('<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/>'
            '</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>'
            '<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>'
            '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>')
ROOT = Path(__file__).resolve().parents[3]


def one_run(bin_dir: Path, seconds: float, domain: int, workdir: Path) -> dict:
    env = dict(os.environ, CYCLONEDDS_URI=LOOPBACK)
    stats = workdir / "stats.json"
    t0 = time.monotonic()
    node = subprocess.Popen([str(bin_dir / "earshot-node"), "--config", str(ROOT / "examples/node.toml"),
                             "--domain-id", str(domain), "--duration", str(seconds + 2.0),
                             "--stats-json", str(stats)], env=env, stdout=subprocess.PIPE, text=True)
    robot = None
    try:
        line = node.stdout.readline()
        startup = time.monotonic() - t0
        if "running" not in line:
            raise RuntimeError(f"earshot-node did not start: {line.strip()!r}")
        # paper-s1's site: the robot starts at (1, 2.7) heading +x toward two obstacles.
        robot = subprocess.Popen([str(bin_dir / "earshot_fake_robot"), "--domain", str(domain), "--rate", "50",
                                  "--duration", str(seconds), "--x", "1.0", "--y", "2.7", "--speed", "0.5",
                                  "--obstacle", "3.5", "2.75", "0.4", "6.0", "2.75", "0.4"],
                                 env=env, stdout=subprocess.PIPE, text=True)
        robot_out, _ = robot.communicate(timeout=seconds + 30)
        node_out, _ = node.communicate(timeout=30)
        result = json.loads(stats.read_text())
        result["startup_s"] = startup
        result["robot"] = robot_out.strip()
        return result
    finally:
        for p in (robot, node):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", type=Path, default=ROOT / "build/host-release/bin")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--load", type=int, default=0, help="CPU-bound processes to run beside the node")
    args = ap.parse_args()
    for exe in ("earshot-node", "earshot_fake_robot"):
        if not (args.bin / exe).exists():
            print(f"node_bench: {args.bin / exe}: not built (build the host-release preset)", file=sys.stderr)
            return 2
    domain = 100 + os.getpid() % 100
    print(f"earshot-node at 50 Hz, a peer publishing odom and cmd_vel_in at 50 Hz, {args.seconds:.0f} s per run, "
          f"{args.load} CPU-bound processes beside them")
    print("| run | start-up [s] | ticks | period mean [us] | jitter p50 / p99 / max [us] | exec p99 [us] |"
          " overruns | commands out |")
    print("|---|---|---|---|---|---|---|---|")
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.load)]
    try:
        with tempfile.TemporaryDirectory(prefix="earshot-node-bench-") as tmp:
            for run in range(1, args.runs + 1):
                report(run, one_run(args.bin, args.seconds, domain, Path(tmp)))
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    return 0


def report(run: int, r: dict) -> None:
    print(f"| {run} | {r['startup_s']:.3f} | {r['ticks']} | {r['period_mean_us']:.1f} | "
          f"{r['jitter_p50_us']} / {r['jitter_p99_us']} / {r['jitter_max_us']} | {r['exec_p99_us']} | "
          f"{r['overruns']} | {r['commands_published']} |")
    print(f"|   | {r['robot']} |||||||")


if __name__ == "__main__":
    sys.exit(main())
