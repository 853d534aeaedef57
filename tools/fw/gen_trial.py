#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Compiles a scenario and its audio into the firmware's fixed trial.

usage: gen_trial.py --scenario S.toml --out-dir DIR [--render-tool PATH] [--seed 1] [--trial 0]

Reads the same scenario TOML the host simulator reads (keys: docs/scenarios.md) and the same
audio: [audio] file = WAV (mono, 16-bit PCM, read from offset_s), or [audio] timeline rendered
by --render-tool, a host build of the simulator's own sim::renderJackhammer (so the clip is the
very one the simulator synthesises for that scenario). Writes, atomically (temp + rename):
  DIR/trial_data.hpp  geometry, route, controller parameters (float hex literals, rounded from
                      double exactly as static_cast<float> rounds) and the clip's length
  DIR/trial_clip.raw  the PCM clip, int16 little-endian
  DIR/trial_clip.S    puts the clip in section .audio_clip (symbol earshot_trial_clip) by .incbin
The trial is trial --trial of a study seeded --seed, exactly as `earshot-sim run --seed S`
perturbs it (sim::perturbObstacles with sim::trialSeed: SplitMix64, 53-bit uniform doubles,
each centre shifted by U(-f r, f r) per axis, f = perturbation.center_factor); --trial -1 keeps
the nominal geometry (which is a degenerate head-on case for paper-s2: the robot stops).
Errors: one line "gen_trial: FILE: what is wrong", exit 1, nothing written.
"""
import argparse
import math
import os
import struct
import subprocess
import sys
import tempfile
import tomllib
import wave


class GenError(Exception):
    pass


MASK64 = (1 << 64) - 1


def splitmix64(state):
    """sim::splitMix64: returns (new state, output)."""
    state = (state + 0x9E3779B97F4A7C15) & MASK64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return state, z ^ (z >> 31)


def trial_seed(seed, trial):
    """sim::trialSeed."""
    _, a = splitmix64(seed & MASK64)
    _, out = splitmix64(a ^ ((trial * 0xD1B54A32D192ED03) & MASK64))
    return out


class Rng:
    """sim::Rng: uniform01 = (next >> 11) * 2^-53, uniform(lo, hi) = lo + (hi - lo) * u."""

    def __init__(self, seed):
        self.state = seed & MASK64

    def uniform(self, lo, hi):
        self.state, out = splitmix64(self.state)
        return lo + (hi - lo) * (float(out >> 11) * 2.0 ** -53)


def f32(value, where):
    """C++ hex-float literal of float(value), rounded like static_cast<float>(double)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise GenError(f"{where} must be a number, not {value!r}") from None
    if not math.isfinite(x):
        raise GenError(f"{where} must be finite, not {value!r}")
    bits = struct.unpack("<I", struct.pack("<f", x))[0]
    rounded = struct.unpack("<f", struct.pack("<I", bits))[0]
    if math.isinf(rounded):
        raise GenError(f"{where} = {value!r} overflows float")
    return f"{rounded.hex()}f"


def point(value, where):
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value)):
        raise GenError(f"{where} must be an [x, y] pair of numbers")
    return float(value[0]), float(value[1])


def number(table, key, default, where):
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GenError(f"{where}{key} must be a number")
    return float(value)


def load(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as err:
        raise GenError(f"cannot read: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise GenError(f"not valid TOML: {err}") from None


def read_wav(path, offset_s, duration_s):
    try:
        with wave.open(path, "rb") as w:
            if w.getnchannels() != 1 or w.getsampwidth() != 2 or w.getcomptype() != "NONE":
                raise GenError(f"audio file {path}: need mono 16-bit PCM WAV "
                               f"(got {w.getnchannels()} ch, {8 * w.getsampwidth()} bit)")
            rate = w.getframerate()
            start = int(offset_s * rate)
            if start >= w.getnframes():
                raise GenError(f"audio file {path}: offset_s {offset_s} is past its end")
            w.setpos(start)
            data = w.readframes(int(duration_s * rate))
    except (OSError, wave.Error, EOFError) as err:
        raise GenError(f"audio file {path}: cannot read as WAV: {err}") from None
    return rate, data


def render(tool, audio, duration_s, scratch):
    if not tool:
        raise GenError("[audio] timeline needs --render-tool (the host build of sim::renderJackhammer)")
    rate = int(audio.get("sample_rate_hz", 16000))
    intervals = audio.get("timeline", [])
    spans = []
    for i, iv in enumerate(intervals):
        a, b = point(iv, f"audio.timeline[{i}]")
        spans.append(f"{a!r}:{b!r}")
    out = os.path.join(scratch, "render.raw")
    cmd = [tool, "--rate", str(rate), "--duration", repr(duration_s),
           "--snr-db", repr(number(audio, "snr_db", 20.0, "audio.")),
           "--blow-rate-hz", repr(number(audio, "blow_rate_hz", 20.0, "audio.")),
           "--seed", str(int(audio.get("seed", 1))), "--on", ",".join(spans), "--out", out]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        raise GenError(f"render tool failed: {result.stderr.strip() or result.returncode}")
    with open(out, "rb") as f:
        return rate, f.read()


def generate(args, scratch):
    sc = load(args.scenario)
    route = sc.get("route")
    if not isinstance(route, dict) or "waypoints" not in route:
        raise GenError("missing table [route] with waypoints")
    waypoints = [point(w, f"route.waypoints[{i}]") for i, w in enumerate(route["waypoints"])]
    if not 1 <= len(waypoints) <= 32:
        raise GenError("route.waypoints must hold 1..32 points")
    reach = number(route, "reach_tolerance_m", 0.25, "route.")
    time_limit = number(route, "time_limit_s", 60.0, "route.")
    obstacles = []
    for i, o in enumerate(sc.get("obstacles", [])):
        cx, cy = point(o.get("center"), f"obstacles[{i}].center")
        r = number(o, "radius_m", 0.5, f"obstacles[{i}].")
        d = number(o, "d_base_m", 0.0, f"obstacles[{i}].")
        if r <= 0 or d < 0:
            raise GenError(f"obstacles[{i}]: radius_m must be > 0 and d_base_m >= 0")
        obstacles.append((cx, cy, r, d))
    if args.trial >= 0:
        factor = number(sc.get("perturbation", {}), "center_factor", 2.0, "perturbation.")
        rng = Rng(trial_seed(args.seed, args.trial))
        moved = []
        for cx, cy, r, d in obstacles:
            cx += rng.uniform(-factor * r, factor * r)
            cy += rng.uniform(-factor * r, factor * r)
            moved.append((cx, cy, r, d))
        obstacles = moved
    if len(obstacles) > 16:
        raise GenError("at most 16 obstacles fit the firmware (EARSHOT_MAX_OBSTACLES)")
    start = sc.get("start", {})
    sx, sy = point(start.get("position", [0.0, 0.0]), "start.position")
    ctl = sc.get("controller", {})
    c = {k: number(ctl, k, d, "controller.") for k, d in
         [("c1", 3.0), ("c2", 1.0), ("dt_s", 0.1), ("v_des_mps", 0.5), ("k1", 1.0), ("k2", 1.0),
          ("a_max_mps2", 2.5), ("omega_max_radps", 1.0), ("ellipse_aspect", 1.8)]}
    if c["dt_s"] <= 0:
        raise GenError("controller.dt_s must be > 0")
    period_us = int(math.floor(c["dt_s"] * 1e6 + 0.5))  # sim::periodUs (llround)
    ticks = int(math.floor(time_limit / c["dt_s"] + 1e-9))  # sim::tickBudget
    duration_s = ticks * period_us * 1e-6 + 1.0  # as the simulator's buildRiskTimeline

    audio = sc.get("audio")
    if not isinstance(audio, dict) or ("file" not in audio and "timeline" not in audio):
        raise GenError("the firmware trial needs [audio] with 'file' or 'timeline'")
    if "file" in audio:
        wav = audio["file"]
        if not os.path.isabs(wav):
            wav = os.path.join(os.path.dirname(os.path.abspath(args.scenario)), wav)
        rate, pcm = read_wav(wav, number(audio, "offset_s", 0.0, "audio."), duration_s)
    else:
        rate, pcm = render(args.render_tool, audio, duration_s, scratch)
    if rate != 16000:
        raise GenError(f"audio sample rate {rate} Hz: the firmware trial runs its detector at 16000 Hz")
    samples = len(pcm) // 2
    if samples == 0:
        raise GenError("audio clip is empty")

    name = str(sc.get("name", os.path.splitext(os.path.basename(args.scenario))[0]))
    safe_name = "".join(ch for ch in name if ch.isalnum() or ch in "-_. ")
    lines = [
        "// SPDX-License-Identifier: MIT",
        "#pragma once",
        f"// GENERATED by tools/fw/gen_trial.py from {os.path.basename(args.scenario)}: do not edit.",
        f"// Trial {args.trial} of seed {args.seed}" + (" (perturbed centres)." if args.trial >= 0 else " (nominal)."),
        "// Floats are hex literals of the scenario's doubles rounded to float (as static_cast).",
        "#include <cstdint>",
        "",
        "extern \"C\" const std::int16_t earshot_trial_clip[];  // section .audio_clip (trial_clip.S)",
        "",
        "namespace earshot::trial {",
        "",
        f"inline constexpr char kScenarioName[] = \"{safe_name}\";",
        f"inline constexpr int kTrialIndex = {args.trial};",
        f"inline constexpr int kTrialSeed = {args.seed};",
        "struct ObstacleData { float x; float y; float radiusM; float dBaseM; };",
        f"inline constexpr int kObstacleCount = {len(obstacles)};",
        "inline constexpr ObstacleData kObstacles[kObstacleCount > 0 ? kObstacleCount : 1] = {",
    ]
    for i, (cx, cy, r, d) in enumerate(obstacles):
        lines.append(f"    {{{f32(cx, 'x')}, {f32(cy, 'y')}, {f32(r, 'r')}, {f32(d, 'd')}}},  // {cx} {cy} r={r} d={d}")
    if not obstacles:
        lines.append("    {0.0f, 0.0f, 1.0f, 0.0f},")
    lines += ["};", "struct PointData { float x; float y; };",
              f"inline constexpr int kWaypointCount = {len(waypoints)};",
              "inline constexpr PointData kWaypoints[kWaypointCount] = {"]
    for (wx, wy) in waypoints:
        lines.append(f"    {{{f32(wx, 'x')}, {f32(wy, 'y')}}},  // {wx} {wy}")
    lines += ["};",
              f"inline constexpr float kStartX = {f32(sx, 'start.x')};",
              f"inline constexpr float kStartY = {f32(sy, 'start.y')};",
              f"inline constexpr float kStartThetaRad = {f32(number(start, 'heading_rad', 0.0, 'start.'), 'start.heading_rad')};",
              f"inline constexpr float kStartVMps = {f32(number(start, 'speed_mps', 0.0, 'start.'), 'start.speed_mps')};",
              f"inline constexpr float kReachToleranceM = {f32(reach, 'reach')};",
              f"inline constexpr float kTimeLimitS = {f32(time_limit, 'time_limit_s')};",
              f"inline constexpr int kMaxTicks = {ticks};",
              f"inline constexpr std::uint32_t kPeriodUs = {period_us}u;",
              f"inline constexpr float kC1 = {f32(c['c1'], 'c1')};",
              f"inline constexpr float kC2 = {f32(c['c2'], 'c2')};",
              f"inline constexpr float kVDesMps = {f32(c['v_des_mps'], 'v_des')};",
              f"inline constexpr float kK1 = {f32(c['k1'], 'k1')};",
              f"inline constexpr float kK2 = {f32(c['k2'], 'k2')};",
              f"inline constexpr float kAMax = {f32(c['a_max_mps2'], 'a_max')};",
              f"inline constexpr float kOmegaMax = {f32(c['omega_max_radps'], 'omega_max')};",
              f"inline constexpr float kAspect = {f32(c['ellipse_aspect'], 'aspect')};",
              f"inline constexpr int kSampleRateHz = {rate};",
              f"inline constexpr int kClipSamples = {samples};",
              "",
              "}  // namespace earshot::trial",
              ""]
    asm = "\n".join([
        "/* SPDX-License-Identifier: MIT */",
        "/* GENERATED by tools/fw/gen_trial.py: the trial's PCM clip in its own section. */",
        "    .section .audio_clip,\"a\"",
        "    .balign 4",
        "    .global earshot_trial_clip",
        "    .type earshot_trial_clip, %object",
        "earshot_trial_clip:",
        "    .incbin \"trial_clip.raw\"",
        "    .size earshot_trial_clip, . - earshot_trial_clip",
        "#if defined(__linux__)  /* host build: no executable stack */",
        "    .section .note.GNU-stack,\"\",%progbits",
        "#endif",
        ""])
    return {"trial_data.hpp": "\n".join(lines).encode(), "trial_clip.raw": pcm[:2 * samples],
            "trial_clip.S": asm.encode()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--out-dir", required=True)
    parser.add_argument("--render-tool")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--trial", type=int, default=0)
    args = parser.parse_args()
    try:
        os.makedirs(args.out_dir, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=args.out_dir) as scratch:
            files = generate(args, scratch)
            staged = []
            for name, data in files.items():
                tmp = os.path.join(scratch, name + ".tmp")
                with open(tmp, "wb") as f:
                    f.write(data)
                staged.append((tmp, os.path.join(args.out_dir, name)))
            for tmp, final in staged:
                os.replace(tmp, final)
    except GenError as err:
        print(f"gen_trial: {args.scenario}: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"gen_trial: {args.out_dir}: cannot write: {err.strerror}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
