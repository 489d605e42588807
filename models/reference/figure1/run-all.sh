#!/usr/bin/env bash
# Makes or extends all seven Figure-1 reference runs, two at a time (one per
# core), each logged to $RUNS/figure1/CASE.log; see run.sh beside this file.
#
#   nohup models/reference/figure1/run-all.sh [CASE ...] &
set -euo pipefail
cd "$(dirname "$0")/../../.."
runs=${RUNS:-runs}
mkdir -p "$runs/figure1"
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(a cd b e f g h)
printf '%s\n' "${cases[@]}" | xargs -P 2 -I{} sh -c \
  "models/reference/figure1/run.sh {} >>'$runs/figure1/{}.log' 2>&1 && echo 'case {} done' || echo 'case {} FAILED'"
