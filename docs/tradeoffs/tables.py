"""Writes docs/tradeoffs.md from the sweeps of docs/tradeoffs/sweeps.sh (standard library only).

Usage: python3 docs/tradeoffs/tables.py > docs/tradeoffs.md
"""

import csv
import datetime
import re
from pathlib import Path

HERE = Path(__file__).parent
SCRIPT = (HERE / "sweeps.sh").read_text()

CASES = [
    ("taylor_green", "Taylor-Green vortex, Re = 100, to t = 0.5 s",
     "base: the shipped scene at dx = 0.025 (40 x 40 particles): Wendland C2, summation density, "
     "laminar viscosity, symplectic, safety 0.2, shifting A = 6. The error is that of the kinetic "
     "energy's decay rate (swept again on 2026-12-21; the other cases' sweeps are of 2026-12-18). "
     "Until 2026-12-21 it was the largest speed's, which at 40 x 40 carries the particles' noise: "
     "safety 0.1, 0.2, 0.3 and 0.4 gave +11, +31, -4.9 and +16 % on the speed and +16.4, +17.0, "
     "+16.2 and +17.8 % on the energy. The validation case checks both (`tests/taylor_green_2d.rs`; "
     "at 50, 100 and 200 particles a side the energy's rate is 10.6, 7.5 and 5.4 % too high)",
     [0.1, 0.2]),
    ("poiseuille", "Poiseuille start-up, to t = 0.4 s",
     "base: the shipped scene (dx = L/40): Wendland C2, continuity density, laminar viscosity, "
     "generalised walls, symplectic, safety 0.2, no shifting", [0.02, 0.05]),
    ("dam_break", "2D dam break, to t = 0.6 s (T = 2.66)",
     "base: the shipped scene at dx = 0.04 (1,250 fluid particles): Wendland C2, continuity "
     "density with Fourtakas diffusion, artificial viscosity 0.02, dynamic boundary particles, "
     "symplectic, safety 0.2, no shifting. The `shifting` table was swept again on 2026-12-25, "
     "with the rule that a delta-plus shift never moves a particle towards a wall (without it: "
     "`DeltaPlus` 3.95 %), on a machine about 3.2 times slower than the one of the other tables "
     "and while another job ran (the base run: 8.07 s there, 5.46 s on 2026-12-24 with nothing "
     "else running, 2.66 to 2.73 s in the other tables): compare wall seconds within a table. "
     "With `Fickian(towards_walls: false)` (the rule applied to the Fickian shifting, measured "
     "2026-12-25, not a row) the front error is 4.84 %", [0.02, 0.05]),
    ("lobovsky", "Lobovsky et al. 2014 dam break, H = 300 mm, 2D, to T = 6: the noise of a wall-pressure signal",
     "base: the shipped scene at dx = H/30 (1,800 fluid particles): Wendland C2, continuity density "
     "with Fourtakas diffusion, artificial viscosity 0.02, dynamic boundary particles, symplectic, "
     "safety 0.2, no shifting. The error column is the noise of the pressure at sensor 1 (3 mm "
     "above the floor on the downstream wall): the RMS of the signal about its centred 10 ms mean "
     "over the quasi-steady window T in [3.5, 5.5], in rho g H; the accuracy against the "
     "experiment is in the validation report (`sph validate --only lobovsky`). Delta-plus SPH is "
     "the density diffusion of Antuono et al. 2010 (the `density` table) with `shifting: "
     "DeltaPlus()` (the `shifting` tables; the `delta_plus` table has both, with each wall "
     "method). The `shifting`, `shifting_mdbc` and `delta_plus` tables were swept again on "
     "2026-12-25, with the rule that a delta-plus shift never moves a particle towards a wall "
     "(`towards_walls: false`, the default of `DeltaPlus`; `Fickian` rows with it and without "
     "it, its default), on a machine about 3.2 times slower than the one of the other tables "
     "(the f32 yardstick: 4.06e6 against 1.3e7 particle-steps/s), two runs at a time (`--jobs "
     "2`): compare wall seconds within a table, not across tables. `DeltaPlus` without the "
     "rule: 20 % in `shifting`, 26.9 % in `shifting_mdbc`; in `delta_plus` 107 %, 20.2 %, 25 % "
     "and 76.8 % in the order of the table's rows. Antuono's diffusion, which leaves any linear density field alone, doubles the cost "
     "(one more neighbour loop for the renormalised gradient) and here doubles the noise too "
     "(20.6 % against Fourtakas' 11.2 %, swept 2026-12-23): it damps only what is not linear "
     "over a kernel, so, we expect, the long acoustic waves of the impact are left to ring, where "
     "Fourtakas' diffusion damps everything but the hydrostatic part",
     [0.05, 0.1], ["boundaries", "density", "shifting", "shifting_mdbc", "delta_plus"]),
]
FACTORS = ["resolution", "kernel", "density", "viscosity", "integrator", "safety", "shifting"]


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def short(value):
    """A compact label for a varied value."""
    v = value
    for a, b in [('{"Continuity":{"diffusion":"None"}}', "Continuity"),
                 ('{"Continuity":{"diffusion":{"MolteniColagrossi":{"delta":0.1}}}}', "Continuity + Molteni-Colagrossi 0.1"),
                 ('{"Continuity":{"diffusion":{"Fourtakas":{"delta":0.1}}}}', "Continuity + Fourtakas 0.1"),
                 ('{"Continuity":{"diffusion":{"Antuono":{"delta":0.1}}}}', "Continuity + Antuono 0.1")]:
        v = v.replace(a, b)
    v = re.sub(r'\{"Adaptive":\{"safety":([0-9.]+)\}\}', r"Adaptive \1", v)
    v = re.sub(r'\{"Fickian":\{"coefficient":([0-9.]+)\}\}', r"Fickian A = \1", v)
    v = re.sub(r'\{"Fickian":\{"coefficient":([0-9.]+),"towards_walls":false\}\}',
               r"Fickian A = \1, towards_walls: false", v)
    v = re.sub(r'\{"Artificial":\{"alpha":([0-9.e-]+)\}\}', r"Artificial alpha = \1", v)
    v = re.sub(r'\{"Laminar":\{"nu":([0-9.e-]+)\}\}', r"Laminar nu = \1", v)
    v = re.sub(
        r'\{"Laminar":\{"nu":([0-9.e-]+),"lattice_correction":true\}\}',
        r"Laminar nu = \1, lattice-corrected",
        v,
    )
    v = v.replace('{"Laminar":{}}', "Laminar").replace("null", "none")
    v = v.replace('{"DeltaPlus":{}}', "DeltaPlus")
    v = re.sub(r'\[\{"(\w+)":\{\}\}\]', r"\1", v)
    v = re.sub(r'\[\{"Mdbc":\{"slip":"FreeSlip"\}\}\]', "Mdbc free-slip", v)
    return v


def command(case, factor):
    for line in SCRIPT.splitlines():
        if line.startswith(f"sweep {case} ") and f" {factor} " in line:
            return line
    return "(not in sweeps.sh)"


def fmt(x, digits=3):
    try:
        return f"{float(x):.{digits}g}"
    except ValueError:
        return x or "-"


out = []
out.append("# Speed against accuracy, measured\n")
out.append(
    "Every figure below was measured with `sph sweep` on this project's 2-core machine "
    f"(tables written {datetime.date.today()} by `docs/tradeoffs/tables.py` from the CSV files). "
    "To reproduce them: `bash docs/tradeoffs/sweeps.sh` (each line `sweep CASE SCENE FACTOR "
    "BASE... -- VARY...` is one `sph sweep scenes/SCENE --vary VARY --set BASE... --set "
    "outputs=[] --out docs/tradeoffs/CASE/FACTOR`), then `python3 docs/tradeoffs/tables.py > "
    "docs/tradeoffs.md`. Each sweep varies one factor from the case's base set-up; the error "
    "is the case's validation metric (`sph_validate::metrics`); wall seconds are for the whole "
    "run with 2 threads, one run at a time; heap bytes/particle is the heap the simulation held "
    "at the end of the run over its fluid and wall particles (`heap_bytes_per_particle` of "
    "`summary.json`: the ECS's records and tables, the arrays, the grid and every buffer). The sweeps ran beside other work on the machine, "
    "so the wall times are comparable within a table and only roughly between tables. "
    "Precision: positions and all arithmetic are f64 only (no f32 option), so there is no "
    "precision sweep.\n")
for case, title, base, thresholds, *factors in CASES:
    out.append(f"\n## {title}\n\n{base}.\n")
    everything = []
    for factor in (factors[0] if factors else FACTORS):
        path = HERE / case / factor / "sweep.csv"
        if not path.exists():
            out.append(f"\n### {factor}\n\nnot measured (no `{path.relative_to(HERE.parent.parent)}`).\n")
            continue
        rows = read(path)
        key = [k for k in rows[0].keys() if k not in (
            "run", "status", "fluid_particles", "steps", "wall_seconds",
            "particle_steps_per_second", "bytes_per_particle", "heap_bytes_per_particle",
            "peak_memory_mib",
            "metric", "error", "diagnosis")][0]
        metric = next((r["metric"] for r in rows if r["metric"]), "")
        out.append(f"\n### {factor} (`{key}`)\n")
        out.append(f"\n`{command(case, factor)}` ([Pareto plot]({case}/{factor}/pareto.png)); error: {metric}.\n")
        out.append("\n| value | status | fluid particles | steps | wall s | particle-steps/s | heap bytes/particle | peak MiB | error |")
        out.append("|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            err = f"{100 * float(r['error']):.3g} %" if r["error"] else "-"
            status = r["status"] if r["status"] == "completed" else f"**{r['status']}**"
            out.append(
                f"| {short(r[key])} | {status} | {r['fluid_particles']} | {r['steps']} | "
                f"{fmt(r['wall_seconds'])} | {fmt(r['particle_steps_per_second'])} | "
                f"{fmt(r['heap_bytes_per_particle'])} | {fmt(r['peak_memory_mib'])} | {err} |")
            if r["error"]:
                everything.append((float(r["wall_seconds"]), float(r["error"]), factor, short(r[key])))
        bad = [r for r in rows if r["status"] != "completed"]
        for r in bad:
            out.append(f"\n{short(r[key])}: {r['diagnosis'][:300]}")
        out.append("")
    out.append("\n**Recommendations** (the cheapest run measured that reaches each error; the other factors at the base):\n")
    for t in thresholds:
        ok = sorted(x for x in everything if x[1] < t)
        if ok:
            w, e, f, v = ok[0]
            out.append(f"- for an error under {100 * t:g} %: {f} = {v}, {w:.3g} s, error {100 * e:.3g} %.")
        else:
            out.append(f"- no run measured reached an error under {100 * t:g} %.")
    if everything:
        w, e, f, v = min(everything, key=lambda x: x[1])
        out.append(f"- the most accurate run measured: {f} = {v}, {w:.3g} s, error {100 * e:.3g} %.")
print("\n".join(out))
