# SPDX-License-Identifier: MIT
"""The simulator's study, as ``earshot-sim run`` makes it (docs/sim.md), from Python.

``run(scenario, controllers, trials, seed, ...)`` calls the same C++ function as the command line
(``sim::runScenarioStudy``), so its summary is the document ``earshot-sim run --json`` writes for
the same scenario and seed, bit for bit.
"""
import json
import math
import numbers
import os

from ._earshot import sim as _sim

CONTROLLERS = tuple(_sim.CONTROLLERS)

__all__ = ["run", "Results", "load_scenario", "scenario_toml", "unicycle_flow", "CONTROLLERS"]


class Results:
    """What ``run`` returns.

    Attributes:
      summary   the JSON summary as a dict (``json.loads`` of ``json``)
      json      its text, exactly as ``earshot-sim run --json`` writes it
      table     the Markdown tables ``earshot-sim run`` prints
      trials    {controller: {field: numpy array}}: every per-trial field of the summary (NaN
                and inf kept where the JSON writes null), plus ``audio_fault_ticks``
      traces    {controller: {trial: {column: numpy array}}} for the trials given as ``trace``:
                t_s, time_us, tick, state (T, 4) [x, y, v, theta], u_nom (T, 2), u (T, 2), z,
                waypoint_index, route_status, filter_status, per obstacle barrier h1, h2,
                rhs (T, m) and lg_h2 (T, m, 2) (NaN where the tick had no barrier), and the
                trial's perturbed obstacles (m, 4) [x, y, radius, d_base]
      risk      the risk timeline: z and faulted per tick, the detector's hops, a description
      obstacles the scenario's (unperturbed) obstacles, (x, y, radius, d_base) each
      seconds   wall time of the study, as the command line reports it
    """

    def __init__(self, raw):
        self.json = raw["json"]
        self.summary = json.loads(self.json)
        self.table = raw["table"]
        self.trials = raw["trials"]
        self.traces = raw["traces"]
        self.risk = raw["risk"]
        self.obstacles = raw["obstacles"]
        self.seconds = raw["seconds"]
        self.scenario = raw["scenario_name"]

    def __repr__(self):
        return "Results(scenario=%r, trials=%d, controllers=%s)" % (
            self.scenario, self.summary["trials"], list(self.summary["controllers"]))


def _toml_key(key):
    if not isinstance(key, str) or not key:
        raise ValueError("scenario keys must be non-empty strings, got %r" % (key,))
    if all(c.isalnum() or c in "-_" for c in key):
        return key
    return _toml_value(key, "a key")


def _toml_value(value, where):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # the shortest text that reads back to the same double
    if isinstance(value, str):
        # A JSON string (UTF-8, control characters escaped) is a TOML basic string.
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _toml_value(value.tolist(), where)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, where) for v in value) + "]"
    raise ValueError("scenario value at %s has an unsupported type %s" % (where, type(value).__name__))


def _is_tables(value):
    return isinstance(value, (list, tuple)) and len(value) > 0 and all(isinstance(v, dict) for v in value)


def scenario_toml(scenario):
    """The TOML text of a scenario given as a dict (the keys of docs/scenarios.md): tables as
    dicts, arrays of tables (``obstacles``, ``walls``) as lists of dicts."""
    if not isinstance(scenario, dict):
        raise ValueError("scenario must be a dict")
    lines = []

    def table(path, d):
        plain = [(k, v) for k, v in d.items() if not isinstance(v, dict) and not _is_tables(v)]
        nested = [(k, v) for k, v in d.items() if isinstance(v, dict) or _is_tables(v)]
        if path and (plain or not nested):
            lines.append("[%s]" % ".".join(path))
        for k, v in plain:
            lines.append("%s = %s" % (_toml_key(k), _toml_value(v, ".".join(path + [str(k)]))))
        for k, v in nested:
            sub = path + [_toml_key(k)]
            if isinstance(v, dict):
                table(sub, v)
                continue
            for item in v:
                lines.append("[[%s]]" % ".".join(sub))
                for kk, vv in item.items():
                    if isinstance(vv, dict) or _is_tables(vv):
                        raise ValueError("scenario: tables inside [[%s]] are not supported" % ".".join(sub))
                    lines.append("%s = %s" % (_toml_key(kk), _toml_value(vv, ".".join(sub + [str(kk)]))))

    table([], scenario)
    return "\n".join(lines) + "\n"


def _path_text(value, what):
    """A file path as the product takes it (UTF-8, no NUL); ValueError otherwise."""
    path = os.fspath(value)
    if isinstance(path, bytes):
        raise ValueError("%s must be a str path, not bytes" % what)
    if "\0" in path:
        raise ValueError("%s contains a NUL character" % what)
    try:
        path.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("%s is not valid UTF-8" % what) from None
    return path


def _source(scenario, base_dir):
    """(path, text) of a scenario given as a file or a dict."""
    if isinstance(scenario, dict):
        base = _path_text(base_dir, "base_dir") if base_dir is not None else os.getcwd()
        return os.path.join(base, "<scenario dict>"), scenario_toml(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        path = _path_text(scenario, "scenario path")
        if not path:
            raise ValueError("scenario path is empty")
        return path, ""
    raise ValueError("scenario must be a TOML file path or a dict")


def load_scenario(scenario, base_dir=None):
    """The scenario as the product reads it: name, arena, walls (ax, ay, bx, by) including the
    boundary, obstacles (x, y, radius, d_base), start (x, y, v, theta), waypoints, tolerances,
    controller values and the audio timeline's ON intervals. ValueError with the product's
    message for a bad scenario, FileNotFoundError for a missing file."""
    path, text = _source(scenario, base_dir)
    return _sim.scenario(path, text)


def unicycle_flow(state, u, dt):
    """The simulated plant's exact solution: [x, y, v, theta] after dt seconds under a constant
    u = [a, omega] (double precision, as earshot-sim integrates its trials)."""
    return _sim.unicycle_flow(state, u, dt)


def _what(value):
    """A value for a one-line message: short reprs as they are, anything else by its type."""
    text = repr(value)
    return text if len(text) <= 40 and "\n" not in text else "a " + type(value).__name__


def _int(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError("%s must be an integer, got %s" % (name, _what(value)))
    return int(value)


def run(scenario, controllers="all", trials=15, seed=1, detector="robust", audio=None, jobs=0, shard="1/1",
        trace=False, base_dir=None):
    """Runs a scenario's Monte Carlo study, as ``earshot-sim run`` does; returns ``Results``.

    scenario     a scenario TOML file (str or path), or a dict of its keys (docs/scenarios.md)
    controllers  'all', 'paper', 'barrier', a name or a comma list (or a list of names)
    trials, seed the study (trial t uses a seed derived from (seed, t))
    detector     'paper' or 'robust': the detector run over the scenario's audio
    audio        an audio file replacing the scenario's audio (played from t = 0)
    jobs         worker threads (0: all cores); the results do not depend on it
    shard        'K/N' (or (K, N)): only trials t with t mod N = K - 1
    trace        False, True (every trial) or trial indices: keep those trials' telemetry
    base_dir     a dict scenario's directory, for relative audio file names (default: cwd)

    Raises ValueError with the product's one-line message for bad settings or a bad scenario,
    FileNotFoundError for a missing scenario or audio file.
    """
    if isinstance(controllers, (list, tuple)):
        if not controllers or not all(isinstance(c, str) for c in controllers):
            raise ValueError("controllers must be a non-empty list of names")
        controllers = ",".join(controllers)
    if not isinstance(controllers, str):
        raise ValueError("controllers must be a string or a list of names")
    if not isinstance(detector, str):
        raise ValueError("detector must be paper or robust")
    trials = _int(trials, "trials")
    seed = _int(seed, "seed")
    if seed < 0 or seed >= 2 ** 64:
        raise ValueError("seed must be in 0..2^64-1")
    jobs = _int(jobs, "jobs")
    # (the C++ side checks these too; out of int64 range they would not reach it as numbers)
    if not 1 <= trials <= 10000000:
        raise ValueError("trials must be in 1..10000000")
    if not 0 <= jobs <= 256:
        raise ValueError("jobs must be in 0..256")
    if isinstance(shard, (list, tuple)):
        if len(shard) != 2:
            raise ValueError("shard must be 'K/N' or (K, N)")
        shard = "%d/%d" % (_int(shard[0], "shard[0]"), _int(shard[1], "shard[1]"))
    if not isinstance(shard, str):
        raise ValueError("shard must be 'K/N' or (K, N)")
    if trace is True:
        traced = list(range(max(0, min(trials, 10000000))))
    elif trace is False or trace is None:
        traced = []
    elif isinstance(trace, numbers.Integral):
        traced = [int(trace)]
    else:
        try:
            traced = [_int(t, "trace") for t in trace]
        except TypeError:
            raise ValueError("trace must be True, False or trial indices") from None
    for t in traced:
        if not 0 <= t < trials:
            raise ValueError("trace: trial %d is not in 0..%d" % (t, trials - 1))
    if audio is not None and not isinstance(audio, (str, os.PathLike)):
        raise ValueError("audio must be a file path or None")
    if base_dir is not None and not isinstance(base_dir, (str, os.PathLike)):
        raise ValueError("base_dir must be a directory path or None")
    audio_path = "" if audio is None else _path_text(audio, "audio path")
    path, text = _source(scenario, base_dir)
    raw = _sim.run(path, text, controllers, trials, seed, detector, audio_path, shard, jobs, traced)
    return Results(raw)
