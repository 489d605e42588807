#!/usr/bin/env bash
# The onset of patterns with and without friction (Moon, Swift & Swinney 2004:
# about 2.5 with friction, about 1.9 for smooth grains): Γ swept up and then
# down at f* = 0.4, continuing each Γ from the final state of the one before
# (`shaken edmd run --initial`), so that hysteresis shows.
#
#   models/reference/onset/sweep.sh FRICTION [SIDE CYCLES [LEGS]]
#
# FRICTION is `rough` (μ = 0.5, β0 = 0.35) or `smooth` (μ = 0, no rotation).
# The smooth sweep covers Γ = 1.6 … 2.6 (the expected onset is about 1.9),
# the rough one 2.0 … 3.0 (about 2.5): below Γ ≈ 2
# the rough layer rests on the plate for most of each cycle and its grains,
# bouncing at tiny speeds, collide without bound (at Γ = 1.6, 2,650
# collisions per grain per cycle, 13 times the smooth layer's, and growing),
# so the sweep would not end.
# SIDE is the box side in σ (default 50: 15,000 grains at h = 5.42σ, several
# wavelengths), CYCLES the cycles per Γ (default 40: the bundle's summary reads
# the second half). Runs go to $RUNS/onset/FRICTION/{up,down}/GAMMA (default
# RUNS=runs); each finished Γ is bundled to
# models/reference/onset/FRICTION/{up,down}/GAMMA (scene, provenance, summary,
# metrics and spectrum). LEGS is `both` (default: up, then down from the top
# of the up leg), `up`, or `down`: the down leg alone, from a fresh start at
# the top Γ, so that the two legs can run at once on two cores.
# Calling the script again resumes: finished Γ are skipped, an
# interrupted one is resumed. SHAKEN names the binary (default
# target/release/shaken).
set -euo pipefail
cd "$(dirname "$0")/../../.."
friction=${1:?usage: $0 rough|smooth [SIDE CYCLES [both|up|down]]}
side=${2:-50}
cycles=${3:-40}
legs=${4:-both}
shaken=${SHAKEN:-target/release/shaken}
runs=${RUNS:-runs}/onset/$friction
case $friction in
  rough) effects='friction = { mu = 0.5, beta0 = 0.35 }' ;;
  smooth) effects='' ;;
  *) echo "FRICTION is rough or smooth, not $friction" >&2; exit 2 ;;
esac
particles=$(python3 -c "print(round(60000 * ($side / 100.0) ** 2))")
case $friction in
  rough) low=20 high=30 ;;
  smooth) low=16 high=26 ;;
esac
up=() down=()
for ((k = low; k <= high; k++)); do up+=("${k:0:1}.${k:1}"); done
for ((k = high - 1; k >= low; k--)); do down+=("${k:0:1}.${k:1}"); done
case $legs in
  both) order=(up down) ;;
  up) order=(up) ;;
  down) order=(down) down=("${up[-1]}" "${down[@]}") ;;
  *) echo "LEGS is both, up or down, not $legs" >&2; exit 2 ;;
esac
prev=""
for leg in "${order[@]}"; do
  if [ $leg = up ]; then gammas=("${up[@]}"); else gammas=("${down[@]}"); fi
  for g in "${gammas[@]}"; do
    dir=$runs/$leg/$g
    bundle=models/reference/onset/$friction/$leg/$g
    mkdir -p "$dir"
    cat > "$dir.toml" <<SCENE
# Onset sweep ($friction, $leg): Γ = $g, f* = 0.4, ${side}σ box, h = 5.42σ.
model = "edmd"

[drive]
gamma = $g
f_star = 0.4

[layer]
box = [$side.0, $side.0]
particles = $particles
sides = "periodic"

[effects]
$effects
restitution = { e0 = 0.7, law = "bizon" }
polydispersity = { width = 0.01 }
contact_time = { tc = 1e-4 }

[run]
cycles = $cycles
seed = 2004

[observe]
flight = { bins = 200 }
height_field = { phases = [0.0, 0.5], cell = 1.0 }
SCENE
    if [ -f "$bundle/summary.json" ]; then
      :
    elif [ -f "$dir/state.bin" ]; then
      "$shaken" -q edmd run --resume "$dir"
    elif [ -z "$prev" ]; then
      "$shaken" -q edmd run "$dir.toml" --out "$dir" --force
    else
      "$shaken" -q edmd run "$dir.toml" --out "$dir" --force --initial "$prev"
    fi
    if [ ! -f "$bundle/summary.json" ]; then
      "$shaken" -q edmd bundle "$dir" --to "$bundle" --tables-only \
        --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
    fi
    prev=$dir
  done
done
