"""Reads a run's ParaView output with meshio, an independent VTK reader, and checks it.

Usage: python check_vtk.py RUN_DIR

RUN_DIR is the output of a 2D scene started at rest under gravity (the shipped dam break),
written with `outputs: [Vtk(..), Csv(..)]` at the same times. Checks, for every frame that
frames.pvd lists: the point count is the fluid plus wall count of summary.json; the point
data are velocity, density, pressure, kind, material and id; ids are 0..n-1 once each; kinds
count the fluid and wall particles. Frame 0 holds the hydrostatic start: zero velocity, and
for the fluid p = rho0 g (H - y) and rho = rho0 (1 + p / B)^(1 / gamma), B = c0^2 rho0 / gamma
(Tait). Each frame equals the CSV frame of the same index, particle by particle.
Exits 1 with the reason when a check fails.
"""

import csv
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np

FIELDS = {"velocity", "density", "pressure", "kind", "material", "id"}


def fail(message):
    print(f"check_vtk: FAILED: {message}")
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main(run_dir):
    import json

    summary = json.loads((run_dir / "summary.json").read_text())
    n_fluid = summary["fluid_particles"]
    n_wall = summary["boundary_particles"]
    n = n_fluid + n_wall
    scene = summary["resolved_scene"]
    frames = [
        (float(d.get("timestep")), d.get("file"))
        for d in ET.parse(run_dir / "frames.pvd").getroot().iter("DataSet")
    ]
    check(len(frames) >= 2, f"frames.pvd lists {len(frames)} frames, expected at least 2")

    for index, (t, name) in enumerate(frames):
        mesh = meshio.read(run_dir / name)
        data = mesh.point_data
        check(len(mesh.points) == n, f"{name}: {len(mesh.points)} points, summary says {n}")
        check(set(data) == FIELDS, f"{name}: point data {sorted(data)}, expected {sorted(FIELDS)}")
        ids = data["id"].astype(np.int64).ravel()
        check(sorted(ids.tolist()) == list(range(n)), f"{name}: ids are not 0..{n - 1} once each")
        kind = data["kind"].ravel()
        check(int((kind == 0).sum()) == n_fluid, f"{name}: {(kind == 0).sum()} fluid points")
        check(int((kind == 1).sum()) == n_wall, f"{name}: {(kind == 1).sum()} wall points")

        # The same frame as CSV (written by another code path, as text).
        csv_path = run_dir / "frames_csv" / f"frame_{index:06d}.csv"
        with open(csv_path) as f:
            rows = {int(r["id"]): r for r in csv.DictReader(f)}
        order = np.argsort(ids)
        pts, vel = mesh.points[order], data["velocity"][order]
        rho, p = data["density"].ravel()[order], data["pressure"].ravel()[order]
        for i in range(n):
            r = rows[i]
            for got, want, what in [
                (pts[i][0], r["x"], "x"), (pts[i][1], r["y"], "y"),
                (vel[i][0], r["u"], "u"), (vel[i][1], r["v"], "v"),
                (rho[i], r["rho"], "rho"), (p[i], r["p"], "p"),
            ]:
                check(float(got) == float(want),
                      f"{name}: particle {i} {what} = {got!r}, the CSV frame says {want}")

        if index == 0:
            check(t == 0.0, f"the first frame is at t = {t}")
            check(np.all(vel == 0.0), f"{name}: velocity is not zero at t = 0")
            material = scene["materials"][0]
            rho0 = material["density"]
            g = -scene["gravity"][1]
            box = scene["blocks"][0]["Box"]
            depth = box["max"][1] - box["min"][1]
            sound = material["sound_speed"]
            c0 = sound["SqrtGH"] * math.sqrt(g * depth) if "SqrtGH" in sound else sound["Fixed"]
            gamma = scene["equation_of_state"]["Tait"]["gamma"]
            b = c0 * c0 * rho0 / gamma
            fluid = data["kind"].ravel()[order] == 0
            y = pts[fluid][:, 1]
            p_expected = rho0 * g * (box["max"][1] - y)
            rho_expected = rho0 * (1.0 + p_expected / b) ** (1.0 / gamma)
            p_err = np.max(np.abs(p[fluid] - p_expected)) / (rho0 * g * depth)
            rho_err = np.max(np.abs(rho[fluid] - rho_expected)) / rho0
            check(p_err < 1e-9, f"{name}: fluid pressure off hydrostatic by {p_err:.3e} of rho0 g H")
            check(rho_err < 1e-12, f"{name}: fluid density off the Tait inverse by {rho_err:.3e}")
    print(f"check_vtk: ok ({len(frames)} frames of {n} points read by meshio {meshio.__version__})")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: check_vtk.py RUN_DIR")
    main(Path(sys.argv[1]))
