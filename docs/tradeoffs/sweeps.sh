#!/usr/bin/env bash
# The sweeps behind docs/tradeoffs.md: for each case, one factor at a time from the case's
# shipped set-up, each into docs/tradeoffs/<case>/<factor>/ (sweep.csv, pareto.png).
# Run from the repository root: bash docs/tradeoffs/sweeps.sh; then
# python3 docs/tradeoffs/tables.py > docs/tradeoffs.md
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q -p sph-cli
sph=target/release/sph
sweep() { # case scene factor base-overrides... -- vary-args...
    local case=$1 scene=$2 factor=$3
    shift 3
    local sets=() vary=()
    while [[ $1 != -- ]]; do sets+=(--set "$1"); shift; done
    shift
    for v in "$@"; do vary+=(--vary "$v"); done
    local out=docs/tradeoffs/$case/$factor
    echo "== $case $factor"
    "$sph" sweep "scenes/$scene" "${vary[@]}" --out "$out" --set 'outputs=[]' "${sets[@]}" --quiet || true
}
KERNELS=kernel=CubicSpline,WendlandC2,WendlandC4,QuinticSpline
DENSITY='density=Summation,{"Continuity":{"diffusion":"None"}},{"Continuity":{"diffusion":{"MolteniColagrossi":{"delta":0.1}}}},{"Continuity":{"diffusion":{"Fourtakas":{"delta":0.1}}}}'
INTEGRATORS=integrator=Euler,Leapfrog,Symplectic
SAFETY='time_step={"Adaptive":{"safety":0.1}},{"Adaptive":{"safety":0.2}},{"Adaptive":{"safety":0.3}},{"Adaptive":{"safety":0.4}}'

# Taylor-Green vortex, Re = 100, to t = 0.5 s; base 40 x 40 (dx = 0.025).
TG=(resolution.dx=0.025 end_time=0.5)
sweep taylor_green taylor_green_2d.ron resolution end_time=0.5 -- resolution.dx=0.04,0.025,0.02,0.0125
sweep taylor_green taylor_green_2d.ron kernel "${TG[@]}" -- "$KERNELS"
sweep taylor_green taylor_green_2d.ron density "${TG[@]}" -- "$DENSITY"
sweep taylor_green taylor_green_2d.ron viscosity "${TG[@]}" materials.0.viscosity=null -- 'viscosity={"Laminar":{"nu":0.01}},{"Laminar":{"nu":0.01,"lattice_correction":true}},{"Artificial":{"alpha":0.02}},{"Artificial":{"alpha":0.1}}'
sweep taylor_green taylor_green_2d.ron integrator "${TG[@]}" -- "$INTEGRATORS"
sweep taylor_green taylor_green_2d.ron safety "${TG[@]}" -- "$SAFETY"
sweep taylor_green taylor_green_2d.ron shifting "${TG[@]}" -- 'shifting=null,{"Fickian":{"coefficient":2.0}},{"Fickian":{"coefficient":6.0}}'

# Poiseuille start-up to t = 0.4 s; base dx = L/40.
PO=(end_time=0.4)
sweep poiseuille poiseuille_2d.ron resolution "${PO[@]}" -- resolution.dx=3.3e-5,2.5e-5,2e-5
# The quintic spline (support 3h) needs dx <= L/50 to keep three supports in the 0.3 mm period.
sweep poiseuille poiseuille_2d.ron kernel "${PO[@]}" resolution.dx=2e-5 -- "$KERNELS"
sweep poiseuille poiseuille_2d.ron density "${PO[@]}" -- "$DENSITY"
sweep poiseuille poiseuille_2d.ron viscosity "${PO[@]}" materials.0.viscosity=null -- 'viscosity={"Laminar":{"nu":1e-6}},{"Laminar":{"nu":1e-6,"lattice_correction":true}},{"Artificial":{"alpha":0.02}}'
sweep poiseuille poiseuille_2d.ron integrator "${PO[@]}" -- "$INTEGRATORS"
sweep poiseuille poiseuille_2d.ron safety "${PO[@]}" -- "$SAFETY"
sweep poiseuille poiseuille_2d.ron shifting "${PO[@]}" -- 'shifting=null,{"Fickian":{"coefficient":2.0}}'

# 2D dam break to t = 0.6 s (T = 2.66); base dx = 0.04.
DB=(resolution.dx=0.04)
sweep dam_break dam_break_2d.ron resolution -- resolution.dx=0.05,0.04,0.025,0.02
sweep dam_break dam_break_2d.ron kernel "${DB[@]}" -- "$KERNELS"
sweep dam_break dam_break_2d.ron density "${DB[@]}" -- "$DENSITY"
sweep dam_break dam_break_2d.ron viscosity "${DB[@]}" -- 'viscosity={"Artificial":{"alpha":0.02}},{"Artificial":{"alpha":0.1}},{"Laminar":{"nu":1e-6}}'
sweep dam_break dam_break_2d.ron integrator "${DB[@]}" -- "$INTEGRATORS"
sweep dam_break dam_break_2d.ron safety "${DB[@]}" -- "$SAFETY"
sweep dam_break dam_break_2d.ron shifting "${DB[@]}" -- 'shifting=null,{"Fickian":{"coefficient":2.0}},{"DeltaPlus":{}}'

# Lobovsky et al. 2014 dam break, H = 300 mm, 2D, to T = 6; base dx = H/30 (1,800 fluid
# particles). The error is the wall-pressure noise at sensor 1 (sph_validate::metrics).
LB=(resolution.dx=0.01)
WALLS='boundaries=[{"DynamicParticles":{}}],[{"GeneralizedWall":{}}],[{"Mdbc":{}}],[{"Mdbc":{"slip":"FreeSlip"}}]'
sweep lobovsky lobovsky_2d.ron boundaries "${LB[@]}" -- "$WALLS"
sweep lobovsky lobovsky_2d.ron density "${LB[@]}" -- 'density={"Continuity":{"diffusion":{"Fourtakas":{"delta":0.1}}}},{"Continuity":{"diffusion":{"Antuono":{"delta":0.1}}}}'
SHIFTS='shifting=null,{"Fickian":{"coefficient":2.0}},{"Fickian":{"coefficient":2.0,"towards_walls":false}},{"DeltaPlus":{}}'
sweep lobovsky lobovsky_2d.ron shifting "${LB[@]}" -- "$SHIFTS"
sweep lobovsky lobovsky_2d.ron shifting_mdbc "${LB[@]}" 'boundaries=[{"Mdbc":{}}]' -- "$SHIFTS"
# Delta-plus SPH (Antuono's diffusion and DeltaPlus shifting) with each wall method.
sweep lobovsky lobovsky_2d.ron delta_plus "${LB[@]}" 'density={"Continuity":{"diffusion":{"Antuono":{"delta":0.1}}}}' 'shifting={"DeltaPlus":{}}' -- "$WALLS"
