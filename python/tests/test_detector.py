# SPDX-License-Identifier: MIT
"""earshot.Detector: a synthetic jackhammer against background noise, int16 and float32 input
alike, any chunking, the fail-safe, and the same hops as `earshot-sim detect` on a WAV file."""
import csv
import subprocess
import wave

import numpy as np
import pytest

import earshot

RATE = 16000


def jackhammer(seconds_on, seconds_total, rate=RATE, seed=1, snr_db=20.0, blow_hz=20.0):
    """int16 audio: site background, a blow train (click, ring, thump, exhaust hiss) while ON."""
    rng = np.random.default_rng(seed)
    n = int(seconds_total * rate)
    g = rng.normal(size=n)
    lp = np.zeros(n)
    acc = 0.0
    for i in range(n):  # one-pole low-pass (rumble)
        acc = 0.9 * acc + 0.1 * g[i]
        lp[i] = acc
    background = 10 ** (-40 / 20) * (0.5 * g + 2.0 * lp) / np.sqrt(0.25 + 0.04 / 0.19 + 0.2)
    hammer = np.zeros(n)
    i0, i1 = int(seconds_on[0] * rate), int(seconds_on[1] * rate)
    t = np.arange(int(0.04 * rate)) / rate
    cycle = int(rate / blow_hz)
    tc = np.arange(cycle) / rate
    blow = seconds_on[0]
    while blow < seconds_on[1]:
        b = int(blow * rate)
        click = np.where(t < 0.002, rng.normal(size=t.size) * np.exp(-t / 0.0007), 0.0)
        shape = click + 0.6 * np.sin(2 * np.pi * 2400 * t) * np.exp(-t / 0.008) + \
            0.5 * np.sin(2 * np.pi * 120 * t) * np.exp(-t / 0.010)
        hiss = 0.25 * rng.normal(size=cycle) * (0.5 + np.exp(-tc / 0.015))
        for part in (hiss, (0.8 + 0.4 * rng.uniform()) * shape):
            end = min(b + part.size, i1)
            hammer[b:end] += part[:end - b]
        blow += (1.0 + 0.1 * (rng.uniform() - 0.5)) / blow_hz
    seg = hammer[i0:i1]
    hammer[i0:i1] *= 10 ** (-40 / 20) * 10 ** (snr_db / 20) / np.sqrt((seg ** 2).mean())
    return np.clip(np.round((background + hammer) * 32767), -32768, 32767).astype(np.int16)


@pytest.fixture(scope="module")
def scene():
    return jackhammer((4.0, 9.0), 12.0)


@pytest.mark.parametrize("kind", ["paper", "robust", "energy"])
def test_hop_states_follow_the_jackhammer(scene, kind):
    d = earshot.Detector(kind, RATE)
    states = d.process(scene)
    assert d.hop_samples == 64 and states.dtype == np.uint8
    assert len(states) == len(scene) // 64
    hop_s = 64 / RATE
    t = (np.arange(len(states)) + 1) * hop_s
    quiet = states[(t > 2.0) & (t < 3.9)]
    loud = states[(t > 5.0) & (t < 8.8)]
    assert quiet.mean() < 0.05, kind
    assert loud.mean() > 0.9, kind


def test_int16_float32_and_float64_are_the_same_samples(scene):
    a = earshot.Detector("robust").process_reports(scene)
    b = earshot.Detector("robust").process_reports(scene.astype(np.float32) / 32768.0)
    c = earshot.Detector("robust").process_reports(scene.astype(np.float64) / 32768.0)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    assert a.dtype.names == ("end_sample", "state", "snr_db", "periodicity", "impulsiveness", "score", "fault",
                             "rms", "floor_rms", "shape")
    np.testing.assert_array_equal(a["end_sample"], (np.arange(len(a)) + 1) * 64)


def test_chunking_does_not_change_the_hops(scene):
    whole = earshot.Detector("robust").process(scene)
    d = earshot.Detector("robust")
    rng = np.random.default_rng(2)
    parts, i = [], 0
    while i < len(scene):
        n = int(rng.integers(0, 700))
        parts.append(d.process(scene[i:i + n]))
        i += n
    np.testing.assert_array_equal(np.concatenate(parts), whole)
    # A strided view is copied to a contiguous one, same result.
    doubled = np.repeat(scene, 2)[::2]
    np.testing.assert_array_equal(earshot.Detector("robust").process(doubled), whole)


def test_fail_safe_on_missing_and_non_finite_audio():
    d = earshot.Detector("robust")
    assert d.process(np.zeros(RATE, np.float32)).max() == 0
    states = d.note_missing(RATE // 2)  # half a second never arrived: the fail-safe forces ON
    assert states[-1] == 1 and d.fault_count > 0
    x = np.zeros(640, np.float32)
    x[5] = np.nan
    with pytest.raises(ValueError, match=r"samples\[5\] is not a finite float32"):
        earshot.Detector("paper").process(x)
    reports = earshot.Detector("paper").process_reports(x, nan="fault")
    assert reports["fault"][0] == 1 and reports["fault"][1] == 0


def test_reset_restarts_the_stream(scene):
    d = earshot.Detector("energy")
    first = d.process(scene[:8000])
    d.reset()
    np.testing.assert_array_equal(d.process(scene[:8000]), first)


def test_same_hops_as_earshot_sim_detect(sim_cli, scene, tmp_path):
    wav = tmp_path / "scene.wav"
    with wave.open(str(wav), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        w.writeframes(scene.tobytes())
    for kind in ("paper", "robust", "energy"):
        out = tmp_path / (kind + ".csv")
        r = subprocess.run([sim_cli, "detect", str(wav), "--detector", kind, "--csv", str(out)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        with open(out) as f:
            rows = list(csv.DictReader(f))
        rep = earshot.Detector(kind, RATE).process_reports(scene)
        assert len(rows) == len(rep)
        np.testing.assert_array_equal([int(r["state"]) for r in rows], rep["state"])
        np.testing.assert_array_equal([int(r["fault"]) for r in rows], rep["fault"])
        # The CLI prints the cues rounded (%.4f, %.6g): the reports round to the same text.
        assert [r["snr_db"] for r in rows] == ["%.4f" % v for v in rep["snr_db"].astype(float)]
        assert [r["score"] for r in rows] == ["%.4f" % v for v in rep["score"].astype(float)]
        assert [r["rms"] for r in rows] == ["%.6g" % v for v in rep["rms"].astype(float)]


@pytest.mark.parametrize("rate", [8000, 22050, 48000])
def test_rates(rate):
    d = earshot.Detector("robust", rate)
    assert d.rate == rate and d.kind == "robust"
    assert len(d.process(np.zeros(rate, np.int16))) == rate // d.hop_samples


def test_bad_arguments():
    with pytest.raises(ValueError, match="unsupported sample rate 4000 Hz"):
        earshot.Detector("robust", 4000)
    with pytest.raises(ValueError, match="detector must be paper, robust or energy"):
        earshot.Detector("loud")
    d = earshot.Detector()
    with pytest.raises(ValueError, match="1-D"):
        d.process(np.zeros((2, 100), np.float32))
    with pytest.raises(ValueError, match="int32"):
        d.process(np.zeros(100, np.int32))
    with pytest.raises(ValueError, match="nan must be"):
        d.process(np.zeros(10, np.float32), nan="skip")
