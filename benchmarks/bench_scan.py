"""govjax against a plain compiled sequential loop, side by side, in one run.

    make bench                                  # installs numba (benchmarks/requirements.txt)
    PYTHONPATH=.:benchmarks/.deps python benchmarks/bench_scan.py [--quick]

Writes benchmarks/results/bench_scan.json and bench_scan.md and prints the tables.

What it measures, all in exact mode at dt 0.01 s, 1 s input interpolated linearly, output
step 0.2 s, open loop + closed loop (3 governors, plant, grid, grid inverse) unless a row
says "open loop only":

1. Main table, on one measured day (the first of the shared week; gaps filled linearly):
   ns per setting-step (median of --repeats, the methods interleaved round-robin so that the
   machine's load hits them alike), CPU time and wall time, the ratio to the yardstick,
   compile time, peak memory (each method once more in a fresh subprocess: peak RSS, and
   the part above the process's RSS before the method ran), and agreement of the distance
   with the yardstick (must be within 1e-9 relative).
2. One long run (the measured week): sequential scan against the time-parallel run
   (govjax.parallel), and the stitching error against the warm-up length.
3. Costs against length (1, 7, 31 days: a synthetic month, the measured week repeated
   forwards and backwards, continuous at the joints, plus a seeded AR(1) perturbation) and
   against the number of settings (1, 16, 256 on one day), each in a fresh subprocess.
4. Sharding: a batch over 2 CPU devices (--xla_force_host_platform_device_count=2, in a
   subprocess) against 1 device, same process.

Numbers from a shared 2-core machine are noisy: compare the ratios within one run, not the
absolute values across runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for p in (HERE / ".deps", HERE, ROOT):
    if p.is_dir() and str(p) not in sys.path:
        sys.path.insert(0, str(p))

import numpy as np  # noqa: E402

DATA = Path(os.environ.get("GOVJAX_SHARED", ROOT.parent / "shared")) / "data" / \
    "nordic_2015-01-01_to_07_statnett_1s.csv.gz"
if not DATA.exists():
    DATA = Path("/work/shared/data/nordic_2015-01-01_to_07_statnett_1s.csv.gz")
STEPS_PER_S = 100  # dt 0.01 s
BATCH = 64


# --------------------------------------------------------------------------- input data
def measured_week() -> np.ndarray:
    """df [pu] of the shared week, gaps filled by linear interpolation (for this benchmark
    only; govjax.data will be the project's loader)."""
    import pandas as pd

    t = pd.read_csv(DATA)
    hz = t["frequency_hz"].astype(float).interpolate(limit_direction="both").to_numpy()
    return (hz - 50.0) / 50.0


def synthetic(days: float, seed: int = 2015) -> np.ndarray:
    """``days`` of 1 s df [pu]: the measured week forwards, backwards, forwards ... (so the
    joints are continuous) plus a seeded AR(1) perturbation (std 2 mHz, 30 s)."""
    week = measured_week()
    n = int(round(days * 86400)) + 1
    parts, k = [], 0
    while sum(p.size for p in parts) < n:
        parts.append(week if k % 2 == 0 else week[::-1][1:])
        k += 1
    x = np.concatenate(parts)[:n]
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    a = math.exp(-1.0 / 30.0)
    e = rng.standard_normal(n) * math.sqrt(1 - a * a) * 0.002 / 50.0
    return x + lfilter([1.0], [1.0, -a], e)


def record(days: float) -> np.ndarray:
    week = measured_week()
    n = int(round(days * 86400)) + 1
    return week[:n] if n <= week.size else synthetic(days)


# --------------------------------------------------------------------------- the methods
SWEEP_KP = np.linspace(0.5, 5.0, 8)
SWEEP_KI = np.array([2.5, 5.0, 10.0, 25.0]) / 12
SWEEP_FDZ = np.array([0.0, 0.0002])


def sweep_settings(n: int):
    """n settings of a kp x ki x floating-dead-zone grid, the defaults first."""
    import govjax

    grid = [govjax.GovernorParams()]
    for f in SWEEP_FDZ:
        for ki in SWEEP_KI:
            for kp in SWEEP_KP:
                grid.append(govjax.GovernorParams(kp=float(kp), ki=float(ki),
                                                  floating_dead_zone=float(f)))
    while len(grid) < n:
        grid += grid[1:]
    return grid[:n]


def _as_dict(r) -> dict:
    return {k: (np.asarray(v).tolist() if not isinstance(v, float) else v)
            for k, v in r._asdict().items()}


def make_methods(df: np.ndarray, names=None) -> dict:
    """name -> (run() -> result, settings, steps per call, description)."""
    import govjax
    from govjax.sim import drivers as sm
    from govjax.sim.batch import simulate_batch
    from govjax.sim.parallel import simulate_time_parallel
    from govjax.sim.sensitivity import gradients

    import yardstick

    n_steps = (df.size - 1) * STEPS_PER_S
    sets = sweep_settings(BATCH)

    def plain():
        # govjax.simulate with the scan's plain arrangement (SimConfig.fast=False): the loop as
        # it was before the perf branch's fast path
        from dataclasses import replace

        x, (nxt, valid) = sm._prepare(df, 1.0, govjax.Numerics())
        cfg = replace(sm.make_config(1.0), fast=False)
        ri = sm.run_inputs(govjax.GovernorParams(), cfg)

        def run():
            s = sm._advance(ri, cfg, sm.initial_state(cfg, x[0]), nxt, valid)
            r = sm.summarize(cfg, sm.finalize(cfg, s), (x.size - 1) * 1.0)
            return _as_dict(r._replace(**{k: float(v) for k, v in r._asdict().items()}))
        return run

    m = {
        "numba full": (lambda: yardstick.run(df), 1,
                       "yardstick: plain compiled loop (numba), full model"),
        "numba open loop only": (lambda: yardstick.run(df, closed_loop=False), 1,
                                 "yardstick, governor only"),
        "govjax exact, 1 setting": (lambda: _as_dict(govjax.simulate(df)), 1,
                                    "govjax.simulate"),
        "govjax exact, 1 setting, open loop only":
            (lambda: _as_dict(govjax.simulate(df, closed_loop=False)), 1,
             "govjax.simulate(closed_loop=False)"),
        "govjax exact, 1 setting, plain arrangement (fast=False)": (plain(), 1,
                                                         "SimConfig(fast=False): the loop as before "
                                                         "the fast path (with its select-based clip)"),
        f"govjax exact, batch of {BATCH}":
            (lambda: _as_dict(simulate_batch(df, sets, batch_size=BATCH)), BATCH,
             "govjax.batch.simulate_batch, vmap, ref. governor unbatched"),
        f"govjax exact, batch of {BATCH}, open loop only":
            (lambda: _as_dict(simulate_batch(df, sets, batch_size=BATCH, closed_loop=False)),
             BATCH, "govjax.batch.simulate_batch(closed_loop=False)"),
        "govjax exact, time-parallel (16 chunks, 900 s warm-up)":
            (lambda: _as_dict(simulate_time_parallel(df, n_chunks=16, warmup_s=900)), 1,
             "govjax.parallel.simulate_time_parallel (approximate: see table 2)"),
        "govjax smooth value": (lambda: _as_dict(govjax.simulate(df, mode="smooth",
                                                                 temperature=1e-6)), 1,
                                "govjax.simulate(mode='smooth', temperature=1e-6)"),
        "govjax smooth value + gradient, forward":
            (lambda: gradients(df, method="forward"), 1,
             "sensitivity.gradients: 3 outputs x 5 settings, jvp"),
        "govjax smooth value + gradient, reverse":
            (lambda: gradients(df, method="reverse"), 1,
             "sensitivity.gradients: 3 outputs x 5 settings, checkpointed vjp"),
    }
    if names is not None:
        m = {k: v for k, v in m.items() if k in names}
    return {k: (f, s, n_steps * s, d) for k, (f, s, d) in m.items()}


# --------------------------------------------------------------------------- timing
def time_interleaved(methods: dict, repeats: int) -> dict:
    out = {}
    for name, (run, _s, _n, _d) in methods.items():
        w0, c0 = time.perf_counter(), time.process_time()
        res = run()
        out[name] = dict(first_wall_s=time.perf_counter() - w0,
                         first_cpu_s=time.process_time() - c0, result=res, wall=[], cpu=[])
        print(f"  first call {name}: {out[name]['first_wall_s']:.2f} s", flush=True)
    for r in range(repeats):
        for name, (run, _s, _n, _d) in methods.items():
            w0, c0 = time.perf_counter(), time.process_time()
            run()
            out[name]["wall"].append(time.perf_counter() - w0)
            out[name]["cpu"].append(time.process_time() - c0)
        print(f"  repeat {r + 1}/{repeats} done", flush=True)
    for name, (_run, _s, n, _d) in methods.items():
        o = out[name]
        o["wall_s"] = float(np.median(o["wall"]))
        o["cpu_s"] = float(np.median(o["cpu"]))
        o["ns_per_setting_step_wall"] = o["wall_s"] / n * 1e9
        o["ns_per_setting_step_cpu"] = o["cpu_s"] / n * 1e9
        # the first call traces and compiles (jit caches by chunk shape); numba compiled at
        # import of its first call: its first call's extra time is the compile time
        o["compile_s"] = max(0.0, o["first_wall_s"] - o["wall_s"])
    return out


def rss_mb() -> float:
    """Current resident set size [MB]."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


class PeakRSS:
    """Samples the resident set size every millisecond while the block runs."""

    def __enter__(self):
        import threading

        self.before = rss_mb()
        self.peak = self.before
        self._stop = threading.Event()

        def poll():
            while not self._stop.wait(0.001):
                self.peak = max(self.peak, rss_mb())

        self._t = threading.Thread(target=poll, daemon=True)
        self._t.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._t.join()
        self.peak = max(self.peak, rss_mb())


def one_method_memory(name: str, df_file: str) -> dict:
    """In this (fresh) process: load the record, run the method once (compiling it) while
    sampling the RSS: its peak, and the peak above the RSS before the method."""
    df = np.load(df_file)
    import govjax  # noqa: F401  (imports JAX, as every method needs)
    import yardstick  # noqa: F401

    methods = make_methods(df, [name])
    with PeakRSS() as m:
        w0 = time.perf_counter()
        methods[name][0]()
    return dict(rss_before_mb=m.before, rss_peak_mb=m.peak, wall_s=time.perf_counter() - w0)


def subprocess_json(args: list, env_extra: dict | None = None, timeout: float = 1800) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(HERE / ".deps"), str(HERE),
                                         env.get("PYTHONPATH", "")])
    env.update(env_extra or {})
    p = subprocess.run([sys.executable, str(Path(__file__).resolve())] + args, env=env,
                       capture_output=True, text=True, timeout=timeout)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("JSON ")]
    if p.returncode or not lines:
        raise RuntimeError(f"subprocess {args} failed:\n{p.stderr[-4000:]}")
    return json.loads(lines[-1][5:])


# --------------------------------------------------------------------------- sections
def agreement(times: dict) -> dict:
    """Each method's indicators against the yardstick's (same setting; batch: entry 0 and
    every 9th setting against the yardstick run on those settings)."""
    ref = times["numba full"]["result"]
    ref_open = times["numba open loop only"]["result"]
    out = {}
    for name, o in times.items():
        r = o["result"]
        if name.startswith("numba"):
            continue
        if "gradient" in name:
            r = dict(distance_pu=r["values"]["distance_pu"], freq_std_hz=r["values"]["freq_std_hz"],
                     movements=r["values"]["movements"])
        if isinstance(r.get("distance_pu"), list):
            r = {k: v[0] for k, v in r.items() if isinstance(v, list)}
        base = ref_open if "open loop only" in name else ref
        d = abs(r["distance_pu"] / base["distance_pu"] - 1)
        s = abs(r["freq_std_hz"] / base["freq_std_hz"] - 1) if "open loop only" not in name \
            else float("nan")
        c = r["movements"] - base["movements"]
        exact = not ("smooth" in name or "time-parallel" in name)
        out[name] = dict(distance_rel=d, std_rel=s, movements_diff=c, exact=exact,
                         ok=(d <= 1e-9 and (math.isnan(s) or s <= 1e-9) and c == 0) if exact
                         else None)
    return out


def batch_agreement(df: np.ndarray, batch_result: dict) -> dict:
    import yardstick

    sets = sweep_settings(BATCH)
    worst = dict(distance_rel=0.0, std_rel=0.0, movements_diff=0.0, n_checked=0)
    for i in range(0, BATCH, 9):
        y = yardstick.run(df, sets[i]._asdict())
        worst["distance_rel"] = max(worst["distance_rel"],
                                    abs(batch_result["distance_pu"][i] / y["distance_pu"] - 1))
        worst["std_rel"] = max(worst["std_rel"],
                               abs(batch_result["freq_std_hz"][i] / y["freq_std_hz"] - 1))
        worst["movements_diff"] = max(worst["movements_diff"],
                                      abs(batch_result["movements"][i] - y["movements"]))
        worst["n_checked"] += 1
    worst["ok"] = worst["distance_rel"] <= 1e-9 and worst["std_rel"] <= 1e-9 and \
        worst["movements_diff"] == 0
    return worst


def gradient_agreement(times: dict) -> dict:
    f = times["govjax smooth value + gradient, forward"]["result"]
    r = times["govjax smooth value + gradient, reverse"]["result"]
    dv = max(abs(f["values"][k] / r["values"][k] - 1) for k in f["values"])
    # each derivative against the largest of its output (units differ between settings, and
    # a derivative near zero has no meaningful relative error)
    dg = max(abs(f["grad"][o][p] - r["grad"][o][p])
             / max(abs(v) for v in r["grad"][o].values())
             for o in f["grad"] for p in f["grad"][o])
    return dict(values_rel=dv, grad_rel=dg, ok=bool(dv <= 1e-9 and dg <= 1e-6))


def long_run(repeats: int) -> dict:
    import govjax
    from govjax.sim.parallel import simulate_time_parallel

    df = measured_week()
    n_steps = (df.size - 1) * STEPS_PER_S
    runs = {
        "sequential (govjax.simulate)": lambda: govjax.simulate(df),
        "time-parallel, 16 chunks, 900 s warm-up":
            lambda: simulate_time_parallel(df, n_chunks=16, warmup_s=900),
        "time-parallel, 64 chunks, 900 s warm-up":
            lambda: simulate_time_parallel(df, n_chunks=64, warmup_s=900),
        "time-parallel, 256 chunks, 900 s warm-up":
            lambda: simulate_time_parallel(df, n_chunks=256, warmup_s=900),
    }
    methods = {k: (v, 1, n_steps, "") for k, v in runs.items()}
    t = time_interleaved(methods, repeats)
    seq = t["sequential (govjax.simulate)"]
    timing = {k: dict(wall_s=v["wall_s"], cpu_s=v["cpu_s"], compile_s=v["compile_s"],
                      speedup_wall=seq["wall_s"] / v["wall_s"],
                      speedup_cpu=seq["cpu_s"] / v["cpu_s"],
                      distance_rel=abs(v["result"].distance_pu / seq["result"].distance_pu - 1),
                      std_rel=abs(v["result"].freq_std_hz / seq["result"].freq_std_hz - 1),
                      movements_diff=v["result"].movements - seq["result"].movements)
              for k, v in t.items()}
    # error against the warm-up length
    warm = []
    for label, p in (("defaults", govjax.GovernorParams()),
                     ("floating dead zone 0.0002", govjax.GovernorParams(floating_dead_zone=2e-4)),
                     ("kp 5, ki 25/12", govjax.GovernorParams(kp=5.0, ki=25 / 12))):
        a = govjax.simulate(df, p)
        for w in (0, 60, 120, 300, 600, 900, 1200, 1800):
            b = simulate_time_parallel(df, p, n_chunks=64, warmup_s=w)
            warm.append(dict(setting=label, warmup_s=w,
                             distance_rel=b.distance_pu / a.distance_pu - 1,
                             std_rel=b.freq_std_hz / a.freq_std_hz - 1,
                             mean_offset_diff_hz=b.freq_mean_offset_hz - a.freq_mean_offset_hz,
                             movements_diff=b.movements - a.movements,
                             movements=a.movements))
    return dict(record="measured week, 604,800 s", n_steps=n_steps, timing=timing,
                warmup=warm)


def one_scaling(kind: str, days: float, n_settings: int, df_file: str) -> dict:
    df = np.load(df_file)
    import govjax
    from govjax.sim.batch import simulate_batch

    import yardstick

    sets = sweep_settings(n_settings)
    if kind == "numba":
        def run(x):
            return [yardstick.run(x, s._asdict()) for s in sets]
    elif kind == "single":
        def run(x):
            return govjax.simulate(x, sets[0])
    else:
        def run(x):
            return simulate_batch(x, sets, batch_size=min(BATCH, n_settings))
    run(df[:7201])  # compiles (the chunk shape is the same for any record >= 1 h)
    with PeakRSS() as m:
        w0, c0 = time.perf_counter(), time.process_time()
        run(df)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    n = (df.size - 1) * STEPS_PER_S * n_settings
    return dict(kind=kind, days=days, settings=n_settings, wall_s=wall, cpu_s=cpu,
                ns_per_setting_step_cpu=cpu / n * 1e9, ns_per_setting_step_wall=wall / n * 1e9,
                rss_before_mb=m.before, rss_peak_mb=m.peak, record_mb=df.nbytes / 2**20)


def one_sharding(n_settings: int, hours: float, repeats: int) -> dict:
    import jax

    from govjax.sim.batch import simulate_batch

    df = measured_week()[: int(hours * 3600) + 1]
    sets = sweep_settings(n_settings)
    runs = {"1 device": jax.devices()[:1], f"{len(jax.devices())} devices": None}
    for devs in runs.values():
        simulate_batch(df[:7201], sets, batch_size=n_settings, devices=devs)
    t = {k: [] for k in runs}
    res = {}
    for _ in range(repeats):
        for k, devs in runs.items():
            w0 = time.perf_counter()
            res[k] = simulate_batch(df, sets, batch_size=n_settings, devices=devs)
            t[k].append(time.perf_counter() - w0)
    n = (df.size - 1) * STEPS_PER_S * n_settings
    (k1, k2) = list(runs)
    return dict(devices=[str(d) for d in jax.devices()], settings=n_settings, hours=hours,
                wall_s={k: float(np.median(v)) for k, v in t.items()},
                ns_per_setting_step_wall={k: float(np.median(v)) / n * 1e9 for k, v in t.items()},
                speedup=float(np.median(t[k1]) / np.median(t[k2])),
                equal=bool(np.array_equal(res[k1].distance_pu, res[k2].distance_pu)
                           and np.array_equal(res[k1].freq_std_hz, res[k2].freq_std_hz)))


FLAG_RUNS = {
    "govjax default (small-while-loop threshold 1e6)": "",
    "loop hoisting off (threshold 0)":
        "--xla_backend_extra_options=xla_cpu_small_while_loop_byte_threshold=0",
    "copy insertion region analysis on": "--xla_cpu_copy_insertion_use_region_analysis=true",
    "thunk runtime off": "--xla_cpu_use_thunk_runtime=false",
    "fusion emitters off": "--xla_cpu_use_fusion_emitters=false",
}


def one_flag_run(hours: float, repeats: int) -> dict:
    """This process's XLA_FLAGS: single setting and batch of 64, and their distance."""
    import govjax
    from govjax.sim.batch import simulate_batch

    df = measured_week()[: int(hours * 3600) + 1]
    sets = sweep_settings(BATCH)
    runs = {"single": lambda: govjax.simulate(df),
            "batch": lambda: simulate_batch(df, sets, batch_size=BATCH)}
    out = {}
    for k, f in runs.items():
        r = f()
        t = []
        for _ in range(repeats):
            c0 = time.process_time()
            f()
            t.append(time.process_time() - c0)
        n = (df.size - 1) * STEPS_PER_S * (BATCH if k == "batch" else 1)
        d = r.distance_pu if k == "single" else r.distance_pu[0]
        out[k] = dict(ns_per_setting_step_cpu=float(np.median(t)) / n * 1e9, distance_pu=float(d))
    return dict(xla_flags=os.environ.get("XLA_FLAGS", ""), **out)


# --------------------------------------------------------------------------- report
def fmt(x, spec=".3g"):
    if x is None:
        return "-"
    if isinstance(x, float) and math.isnan(x):
        return "n/a"
    return format(x, spec)


def report(res: dict) -> str:
    L = []
    L.append("# govjax scan benchmark\n")
    L.append(f"Command: `{res['command']}`  ")
    L.append(f"Machine: {res['machine']}  ")
    L.append(f"XLA_FLAGS: `{res['xla_flags']}`  ")
    L.append("Model: exact mode unless named, dt 0.01 s, 1 s input linearly interpolated, output "
             "step 0.2 s; full model = open-loop governor + closed loop (reference governor, "
             "plant, grid inverse, governor under study, plant, grid). Times: median of "
             f"{res['repeats']} repeats, methods interleaved; CPU time of the process (wall "
             "time beside it; the machine is shared, so wall time is noisier).\n")
    m = res["main"]
    L.append(f"## 1. One setting and a batch, on {m['record']}\n")
    L.append("| method | ns per setting-step (CPU) | (wall) | vs yardstick (CPU) | compile s | "
             "peak RSS MB (above start) | distance vs yardstick | std vs yardstick | "
             "movements diff |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for name, o in m["times"].items():
        yard = m["times"]["numba open loop only" if "open loop only" in name else "numba full"]
        ratio = o["ns_per_setting_step_cpu"] / yard["ns_per_setting_step_cpu"]
        mem = m["memory"].get(name, {})
        a = m["agreement"].get(name)
        agree = ("-", "-", "-") if a is None else (fmt(a["distance_rel"], ".1e"),
                                                   fmt(a["std_rel"], ".1e"),
                                                   fmt(a["movements_diff"], ".0f"))
        mem_s = (f"{mem['rss_peak_mb']:.0f} ({mem['rss_peak_mb'] - mem['rss_before_mb']:.0f})"
                 if mem else "-")
        L.append(f"| {name} | {o['ns_per_setting_step_cpu']:.2f} | "
                 f"{o['ns_per_setting_step_wall']:.2f} | {ratio:.2f}x | {o['compile_s']:.1f} | "
                 f"{mem_s} | {agree[0]} | {agree[1]} | {agree[2]} |")
    L.append("")
    b = m["batch_agreement"]
    L.append(f"Batch against the yardstick run setting by setting ({b['n_checked']} of the "
             f"{BATCH} settings): worst distance {b['distance_rel']:.1e}, std "
             f"{b['std_rel']:.1e}, movements diff {b['movements_diff']:.0f} -> "
             f"{'OK' if b['ok'] else 'FAIL'} (1e-9).  ")
    g = m["gradient_agreement"]
    L.append(f"Gradients: forward vs reverse values {g['values_rel']:.1e}, derivatives "
             f"{g['grad_rel']:.1e} (relative) -> {'OK' if g['ok'] else 'FAIL'}. Smooth values "
             "differ from exact by the relaxation (temperature 1e-6 pu), as the rows show.  ")
    ok = all(a["ok"] for a in m["agreement"].values() if a["exact"])
    L.append(f"All exact methods within 1e-9 of the yardstick: {'OK' if ok else 'FAIL'}.\n")
    L.append("Ratios (CPU time): " + ", ".join(f"{k} {v:.2f}x" for k, v in m["ratios"].items())
             + ".\n")
    lr = res.get("long_run")
    if lr:
        L.append(f"## 2. One long run: {lr['record']}, default setting\n")
        L.append("| method | wall s | CPU s | speed-up (wall) | (CPU) | compile s | distance rel. "
                 "error | std rel. error | movements diff |")
        L.append("|---|---|---|---|---|---|---|---|---|")
        for k, v in lr["timing"].items():
            L.append(f"| {k} | {v['wall_s']:.2f} | {v['cpu_s']:.2f} | {v['speedup_wall']:.2f}x | "
                     f"{v['speedup_cpu']:.2f}x | {v['compile_s']:.1f} | {v['distance_rel']:.1e} | "
                     f"{v['std_rel']:.1e} | {v['movements_diff']:+.0f} |")
        L.append("\nStitching error against the warm-up length (64 chunks of 9,450 s):\n")
        L.append("| setting | warm-up s | distance rel. | std rel. | mean offset diff Hz | "
                 "movements diff (of) |")
        L.append("|---|---|---|---|---|---|")
        for w in lr["warmup"]:
            L.append(f"| {w['setting']} | {w['warmup_s']} | {w['distance_rel']:+.1e} | "
                     f"{w['std_rel']:+.1e} | {w['mean_offset_diff_hz']:+.1e} | "
                     f"{w['movements_diff']:+.0f} ({w['movements']:.0f}) |")
        L.append("")
    sc = res.get("scaling")
    if sc:
        L.append("## 3. Costs against length and number of settings\n")
        L.append("Each row in a fresh process (compiled on 2 h first). Peak RSS of that process; "
                 "'above start' = above its RSS just before the timed run (after import, data and "
                 "compilation; sampled every ms).\n")
        L.append("| what | days | settings | wall s | CPU s | ns per setting-step (CPU) | "
                 "peak RSS MB | above start MB |")
        L.append("|---|---|---|---|---|---|---|---|")
        for r in sc:
            L.append(f"| {r['kind']} | {r['days']:g} | {r['settings']} | {r['wall_s']:.2f} | "
                     f"{r['cpu_s']:.2f} | {r['ns_per_setting_step_cpu']:.2f} | "
                     f"{r['rss_peak_mb']:.0f} | {r['rss_peak_mb'] - r['rss_before_mb']:.0f} |")
        L.append("")
    sh = res.get("sharding")
    if sh:
        L.append("## 4. Sharding a batch over 2 CPU devices\n")
        L.append(f"{sh['settings']} settings, {sh['hours']:g} h of the measured week, "
                 f"devices {sh['devices']}: wall "
                 + ", ".join(f"{k} {v:.2f} s ({sh['ns_per_setting_step_wall'][k]:.2f} ns per "
                             f"setting-step)" for k, v in sh["wall_s"].items())
                 + f"; speed-up {sh['speedup']:.2f}x; results equal: {sh['equal']}. (Wall "
                 "time: with the machine's other core busy with other jobs, two devices cannot "
                 "run at once.)\n")
    fl = res.get("flags")
    if fl:
        L.append("## 5. XLA flags (each in its own process, 2 h of the measured week, CPU time)\n")
        L.append("Not side by side (a flag holds for a whole process): only large differences "
                 "count. 'distance' shows whether the flag changes the result.\n")
        L.append("| flags | single: ns per step | batch of 64: ns per setting-step | distance "
                 "(single) | distance (batch, setting 0) |")
        L.append("|---|---|---|---|---|")
        for label, v in fl.items():
            if "error" in v:
                L.append(f"| {label} (`{v['xla_flags']}`) | failed | | | |")
                continue
            L.append(f"| {label} (`{v['xla_flags'] or 'govjax default'}`) | "
                     f"{v['single']['ns_per_setting_step_cpu']:.1f} | "
                     f"{v['batch']['ns_per_setting_step_cpu']:.2f} | "
                     f"{v['single']['distance_pu']:.12g} | {v['batch']['distance_pu']:.12g} |")
        L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=float, default=1.0, help="record of the main table")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true",
                    help="2 h main table, 3 repeats, no long run/scaling/sharding (smoke test)")
    ap.add_argument("--skip", default="", help="comma list of: memory,long,scaling,sharding")
    ap.add_argument("--out", default=str(HERE / "results" / "bench_scan"))
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--df-file", help=argparse.SUPPRESS)
    ap.add_argument("--scale", help=argparse.SUPPRESS)
    ap.add_argument("--shard", help=argparse.SUPPRESS)
    ap.add_argument("--flagrun", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print("JSON " + json.dumps(one_method_memory(a.one, a.df_file)))
        return
    if a.scale:
        kind, days, n = a.scale.split(",")
        print("JSON " + json.dumps(one_scaling(kind, float(days), int(n), a.df_file)))
        return
    if a.shard:
        n, hours, rep = a.shard.split(",")
        print("JSON " + json.dumps(one_sharding(int(n), float(hours), int(rep))))
        return
    if a.flagrun:
        hours, rep = a.flagrun.split(",")
        print("JSON " + json.dumps(one_flag_run(float(hours), int(rep))))
        return
    skip = set(filter(None, a.skip.split(",")))
    if a.quick:
        a.days, a.repeats = 2 / 24, 3
        skip |= {"long", "scaling", "sharding", "flags"}

    import govjax  # noqa: F401
    import jax

    df = record(a.days)
    res = dict(command="python benchmarks/bench_scan.py " + " ".join(sys.argv[1:]),
               machine=f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                       f"jax {jax.__version__}, numba {__import__('numba').__version__}",
               xla_flags=os.environ.get("XLA_FLAGS", ""), repeats=a.repeats)
    print(f"main table: {a.days:g} days, {a.repeats} repeats", flush=True)
    methods = make_methods(df)
    times = time_interleaved(methods, a.repeats)
    memory = {}
    tmp = Path(tempfile.mkdtemp(prefix="govjax_bench_"))
    np.save(tmp / "main.npy", df)
    if "memory" not in skip:
        for name in methods:
            print(f"  memory: {name}", flush=True)
            memory[name] = subprocess_json(["--one", name, "--df-file", str(tmp / "main.npy")])
    ag = agreement(times)
    y = times["numba full"]["ns_per_setting_step_cpu"]
    yo = times["numba open loop only"]["ns_per_setting_step_cpu"]
    ratios = {
        "exact 1 setting / yardstick (target <= 1.5)":
            times["govjax exact, 1 setting"]["ns_per_setting_step_cpu"] / y,
        "exact 1 setting open loop / yardstick open loop (target <= 1.5)":
            times["govjax exact, 1 setting, open loop only"]["ns_per_setting_step_cpu"] / yo,
        f"batch of {BATCH} per setting / yardstick (target <= 0.5)":
            times[f"govjax exact, batch of {BATCH}"]["ns_per_setting_step_cpu"] / y,
        f"batch of {BATCH} open loop per setting / yardstick open loop":
            times[f"govjax exact, batch of {BATCH}, open loop only"]["ns_per_setting_step_cpu"]
            / yo,
        "fast path / plain scan (1 setting)":
            times["govjax exact, 1 setting"]["ns_per_setting_step_cpu"]
            / times["govjax exact, 1 setting, plain arrangement (fast=False)"]["ns_per_setting_step_cpu"],
    }
    res["main"] = dict(
        record=(f"the first {a.days:g} day(s) of the measured week" if a.days <= 7
                else f"{a.days:g} synthetic days"),
        n_steps=(df.size - 1) * STEPS_PER_S,
        times={k: {kk: vv for kk, vv in v.items() if kk != "result"} for k, v in times.items()},
        memory=memory, agreement=ag, ratios=ratios,
        batch_agreement=batch_agreement(df, times[f"govjax exact, batch of {BATCH}"]["result"]),
        gradient_agreement=gradient_agreement(times))
    if "long" not in skip:
        print("long run (measured week)", flush=True)
        lr = long_run(max(3, a.repeats // 2))
        res["long_run"] = lr
    if "scaling" not in skip:
        sc = []
        for days in (1, 7, 31):
            np.save(tmp / f"days{days}.npy", record(days))
        for kind, days, n in [("single", 1, 1), ("single", 7, 1), ("single", 31, 1),
                              ("numba", 1, 1), ("numba", 7, 1), ("numba", 31, 1),
                              ("batch", 1, 16), ("batch", 7, 16), ("batch", 31, 16),
                              ("batch", 1, 1), ("batch", 1, 256)]:
            print(f"  scaling: {kind} {days} d {n} settings", flush=True)
            sc.append(subprocess_json(["--scale", f"{kind},{days},{n}", "--df-file",
                                       str(tmp / f"days{days}.npy")]))
        res["scaling"] = sc
    if "sharding" not in skip:
        print("  sharding over 2 CPU devices", flush=True)
        res["sharding"] = subprocess_json(
            ["--shard", f"{2 * BATCH},6,3"],
            env_extra={"XLA_FLAGS": "--xla_force_host_platform_device_count=2"})
    if "flags" not in skip:
        fl = {}
        for label, flags in FLAG_RUNS.items():
            print(f"  XLA flags: {label}", flush=True)
            try:
                fl[label] = subprocess_json(["--flagrun", "2,3"], env_extra={"XLA_FLAGS": flags})
            except RuntimeError as e:
                fl[label] = dict(xla_flags=flags, error=str(e)[-300:])
        res["flags"] = fl
    shutil.rmtree(tmp, ignore_errors=True)
    md = report(res)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(res, indent=1, default=float))
    out.with_suffix(".md").write_text(md + "\n")
    print(md)


if __name__ == "__main__":
    main()
