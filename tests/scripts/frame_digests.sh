#!/usr/bin/env bash
# Runs every shipped scene with the `sph` binary given and prints a SHA-256 digest of every
# frame (VTK and CSV) and probe file it writes, one line per file: the record that a change
# leaves the built-in scenes' results byte for byte as they were.
#   tests/scripts/frame_digests.sh BIN OUT_DIR > digests.txt
# Compare two binaries: run it with each and `diff` the two listings.
# The 3D dam break and the cavity run to 0.2 s and 2 s (their full 6 s and 15 s take an hour
# on two cores); the others to their scene's end time.
set -euo pipefail
bin=$1
out=$2
cd "$(dirname "$0")/../.."
mkdir -p "$out"
for scene in scenes/*.ron; do
    stem=$(basename "$scene" .ron)
    end=()
    case "$stem" in
        dam_break_3d_obstacle) end=(--end 0.2) ;;
        lid_driven_cavity_2d) end=(--end 2) ;;
    esac
    "$bin" run "$scene" --out "$out/$stem" --overwrite --quiet --threads 2 "${end[@]}" \
        --set 'outputs=[{"Vtk":{}},{"Csv":{}}]' >/dev/null
    (cd "$out" && find "$stem/frames" "$stem/frames_csv" "$stem/probes" -type f | sort | xargs sha256sum)
done
