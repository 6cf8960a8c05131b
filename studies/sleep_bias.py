#!/usr/bin/env python3
"""What run.sleep saves and what it moves: paired collapses of the fast sweep's columns with
sleep off and on (docs/sleep.md).

Each member of configs/zenit2005/sweep_fast.toml chosen below is prepared once; the same
prepared column then collapses with run.sleep off (the reference) and once per setting of
SETTINGS (its sleep keys), each in its own process on one thread. Per pair: H_f/R0 and R_f/R0 (the
deposit's final_height and final_spread, as the sweep tables), the 99 % mass runout, the
loose count, the arrest time and the collapse's CPU seconds. The pairing removes the packing
noise: sleep starts to act only when the first disk rests, late in a collapse.

    python studies/sleep_bias.py run [--folder runs/sleep] [--aspect 0.5 2 5 8] [--seeds 1 2]
        [--friction 0.3 0.57] [--settings default t5_w0.1]
    python studies/sleep_bias.py table [--folder runs/sleep] [--out docs/sleep]

``run`` is resumable (a finished collapse is not run again; NUMBA_NUM_THREADS=1 is set for
the collapses). ``table`` writes sleep_bias.csv (one row per pair and setting) and sleep_summary.csv
(per setting, per aspect ratio and over all its pairs: the paired mean relative difference on - off of H_f,
R_f and the runout, the mean difference of the loose count, each with its 95 % t interval
and its degrees of freedom n - 1, and the CPU ratio on / off).
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from granucol.analysis import stats  # noqa: E402

SWEEP = ROOT / "configs/zenit2005/sweep_fast.toml"
# the settings of the "on" runs: tag -> run.sleep keys (the defaults where not given)
SETTINGS = {"default": {"sleep": True},
            "t5_w0.1": {"sleep": True, "sleep_time": 5.0, "wake_force": 0.1}}
OBSERVABLES = ("final_height", "final_spread", "runout_mass99")


def _members(folder: Path, aspects, seeds, frictions):
    from granucol.study.sweep import load_sweep, write_members
    sw = load_sweep(str(SWEEP), output=str(folder))
    write_members(sw)
    out = []
    for m in sw.members:
        v = m.values
        if (float(v["column.aspect_ratio"]) in aspects and int(v["run.seed"]) in seeds
                and float(v["material.friction"]) in frictions):
            out.append(m)
    return out


def _with_sleep(path: Path, tag: str) -> Path:
    """The member's config with the sleep keys of SETTINGS[tag], its run file
    <stem>_<tag>.h5, whose prepared column is the member's own (linked)."""
    text = path.read_text()
    stem = path.stem
    keys = "".join(f"{k} = {json.dumps(v)}\n" for k, v in SETTINGS[tag].items())
    text = text.replace(f'output = "{stem}.h5"', f'output = "{stem}_{tag}.h5"\n{keys}')
    on = path.with_name(f"{stem}_{tag}.toml")
    on.write_text(text)
    link = path.with_name(f"{stem}_{tag}_prepared.h5")
    if not link.exists():
        link.symlink_to(path.with_name(stem + "_prepared.h5").name)
    return on


def _granucol(args, cwd) -> float:
    """Run granucol in a process of its own on one thread; its CPU seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    subprocess.run([sys.executable, "-m", "granucol.cli", *args], cwd=cwd, env=env, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def run(folder: Path, aspects, seeds, frictions, tags):
    for m in _members(folder, aspects, seeds, frictions):
        cfg = Path(m.toml)
        cwd = cfg.parent
        if not cfg.with_name(cfg.stem + "_prepared.h5").exists():
            _granucol(["prepare", cfg.name, "-q", "--resume"], cwd)
        for name, path in [("off", cfg)] + [(f"on-{t}", _with_sleep(cfg, t)) for t in tags]:
            report = cfg.with_name(f"{cfg.stem}.{name}.json")
            if report.exists():
                continue
            cpu = _granucol(["collapse", path.name, "-q"], cwd)
            out = subprocess.run([sys.executable, "-m", "granucol.cli", "analyze",
                                  path.with_suffix(".h5").name, "--json"], cwd=cwd, check=True,
                                 capture_output=True, text=True).stdout
            rep = json.loads(out)
            rep["collapse_cpu_seconds"] = cpu
            report.write_text(json.dumps(rep))
            print(f"{cfg.stem} {name}: H_f {rep['final_height']:.4f} R_f {rep['final_spread']:.4f} "
                  f"loose {rep['loose_particles']} t_arrest {rep['arrest_time']} cpu {cpu:.1f} s",
                  flush=True)


def table(folder: Path, out: Path):
    rows = []
    pairs = [(off, tag) for off in sorted(folder.rglob("*.off.json")) for tag in SETTINGS]
    for off, tag in pairs:
        on = off.with_name(off.name.replace(".off.json", f".on-{tag}.json"))
        if not on.exists():
            continue
        a, b = json.loads(off.read_text()), json.loads(on.read_text())
        row = {"setting": tag, "member": off.name[:-len(".off.json")],
               "aspect_ratio": round(a["aspect_ratio"], 3),
               "friction": a["friction"], "n_particles": a["n_particles"]}
        for k in OBSERVABLES + ("loose_particles", "arrest_time", "collapse_cpu_seconds"):
            row[f"{k}_off"], row[f"{k}_on"] = a[k], b[k]
        rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "sleep_bias.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    groups = {}
    for r in rows:
        groups.setdefault((r["setting"], "a" + r["member"].split("_a")[-1]), []).append(r)
        groups.setdefault((r["setting"], "all"), []).append(r)
    summary = []
    for (tag, g), rs in sorted(groups.items()):
        s = {"setting": tag, "aspect": g, "pairs": len(rs)}
        for k in OBSERVABLES:
            iv = stats.mean_interval([r[f"{k}_on"] / r[f"{k}_off"] - 1.0 for r in rs])
            s[f"{k}_rel_diff"], s[f"{k}_half"], s[f"{k}_dof"] = iv["mean"], iv["half"], iv["dof"]
        iv = stats.paired_interval([r["loose_particles_off"] for r in rs],
                                   [r["loose_particles_on"] for r in rs])
        s["loose_diff"], s["loose_half"], s["loose_dof"] = iv["mean"], iv["half"], iv["dof"]
        s["cpu_ratio"] = (sum(r["collapse_cpu_seconds_on"] for r in rs)
                          / sum(r["collapse_cpu_seconds_off"] for r in rs))
        summary.append(s)
    with open(out / "sleep_summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary[0]))
        w.writeheader()
        w.writerows(summary)
    for s in summary:
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in s.items()})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("run", "table"))
    ap.add_argument("--folder", default=str(ROOT / "runs/sleep"))
    ap.add_argument("--out", default=str(ROOT / "docs/sleep"))
    ap.add_argument("--aspect", type=float, nargs="+", default=[0.5, 2.0, 5.0, 8.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--friction", type=float, nargs="+", default=[0.3, 0.57])
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    a = ap.parse_args(argv)
    if a.what == "run":
        run(Path(a.folder), a.aspect, a.seeds, a.friction, a.settings)
    else:
        table(Path(a.folder), Path(a.out))


if __name__ == "__main__":
    main()
