#!/usr/bin/env bash
# The EDMD square pattern the oscillon lattice is held against: Γ = 3.0,
# f* = 0.25, h = 2.97σ in a 160σ box (84,275 grains, about 8 × 8 peaks of
# spacing 20σ), periodic sides, Bizon's restitution law (e0 = 0.7), ±1%
# polydispersity, seed 2003. The top-surface height is recorded every cycle
# at phase 0, where the peaks of the f/2 squares stand; `shaken edmd peaks`
# tracks them on every other cycle.
#
#   models/reference/lattice/run.sh MU [CYCLES [FROM [INITIAL]]]
#
# MU is the grain friction (0.5, 0.35, 0.2, 0.1, 0; 0 means smooth spheres
# without rotation), CYCLES the length (default 600: the lattice's slow modes
# sit near f/20), FROM the first cycle measured (default 300: from a fresh
# layer the peaks order into a square crystal over the first 200 cycles,
# their global four-fold order rising from 0.2 at cycle 30 to 0.74 at cycle
# 230, and the crystal anneals until about cycle 300: the sites' variance is
# 7.6σ² over cycles 200–300 and 1.2–1.35σ² in each later 100 cycles).
# INITIAL, if given, is a run directory whose final particles start this run
# (a friction sweep from the ordered μ = 0.5 lattice: the bundled μ = 0.35
# and 0.1 ran 520 and 420 cycles measured from cycles 120 and 100, μ = 0.2
# 250 from 80). The run goes to $RUNS/lattice/mu-MU (default
# RUNS=runs), resuming the state found there; the bundle (scene, provenance,
# pattern metrics and spectrum, the tracks of the peaks from cycle FROM on,
# their crystal's normal modes by `shaken lattice fit --periodic 160`) is written to
# models/reference/lattice/mu-MU. SHAKEN names the binary (default
# target/release/shaken), COMMIT the commit it was built from (default HEAD).
# BOX (default 160) sets another square side in σ, the grains scaled with the
# area (BOX=170: 95,139 grains, room for a crystal of 64 peaks or more); such
# a run goes to $RUNS/lattice/boxBOX/mu-MU and its bundle to
# models/reference/lattice/boxBOX/mu-MU (`shaken validate lattice --reference
# models/reference/lattice/boxBOX`).
set -euo pipefail
cd "$(dirname "$0")/../../.."
mu=${1:?usage: $0 MU [CYCLES [FROM [INITIAL]]]}
cycles=${2:-600}
from=${3:-300}
initial=${4:-}
shaken=${SHAKEN:-target/release/shaken}
side=${BOX:-160}
if [ "$side" = 160 ]; then
  sub=""
else
  sub="box$side/"
fi
# Grains in proportion to the area, at the 160σ box's depth.
particles=$(python3 -c "print(round(84275 * ($side / 160) ** 2))")
dir=${RUNS:-runs}/lattice/${sub}mu-$mu
bundle=models/reference/lattice/${sub}mu-$mu
if python3 -c "import sys; sys.exit(0 if float('$mu') > 0 else 1)"; then
  friction="friction = { mu = $mu, beta0 = 0.35 }"
else
  friction=""
fi
mkdir -p "$(dirname "$dir")" "$bundle"
cat > "$dir.toml" <<SCENE
# Square pattern for the lattice reference: μ = $mu, Γ = 3.0, f* = 0.25, h = 2.97σ.
model = "edmd"

[drive]
gamma = 3.0
f_star = 0.25

[layer]
box = [$side.0, $side.0]
particles = $particles
sides = "periodic"

[effects]
$friction
restitution = { e0 = 0.7, law = "bizon" }
polydispersity = { width = 0.01 }
contact_time = { tc = 1e-4 }

[run]
cycles = $cycles
seed = 2003

[observe]
height_field = { phases = [0.0], cell = 1.0 }
SCENE
if [ -f "$dir/state.bin" ]; then
  "$shaken" -q edmd run "$dir.toml" --resume "$dir"
elif [ -n "$initial" ]; then
  "$shaken" -q edmd run "$dir.toml" --out "$dir" --initial "$initial"
else
  "$shaken" -q edmd run "$dir.toml" --out "$dir"
fi
"$shaken" -q edmd bundle "$dir" --to "$bundle" --from-cycle "$from" \
  --commit "${COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}"
"$shaken" -q edmd peaks "$dir" --from-cycle "$from" --out "$bundle/peaks.csv" \
  --png "$bundle/peaks.png" --json > "$bundle/peaks.json"
"$shaken" -q lattice fit "$bundle/peaks.csv" --periodic "$side" --json --png "$bundle/crystal.png" \
  > "$bundle/crystal.json" || echo "the tracks are not one crystal in the box (see above)" >&2
