#!/usr/bin/env bash
# The collection recipes' cells (docs/recipes.md), one after another. Every stage resumes, so
# after an interruption (a session's end) the same command goes on where it stopped; a stage
# whose outputs are all there costs seconds. Each stage's JSON lands in OUT/results/TASK/ (vtb
# recipe) or OUT/dagger-operator/TASK/results/ (DAgger): copy it into results/recipes/ as it
# finishes.
#
# usage: scripts/recipes_queue.sh OUT [STAGE ...]
#   OUT     the recipes folder (created or resumed), e.g. runs/recipes
#   STAGE   any of: dart scaling-100 plain-50 dagger scaling-25 scaling-200
#           (default: all but dart, in that order; dart is the disturbed recipe, already in
#           results/recipes/)
# Each stage runs on the pump and the plug (dart also on the switch); 30-120 min a cell on
# 2 cores, about 15 h for the default stages.
set -euo pipefail
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
if [[ $# -ge 1 && ($1 == -h || $1 == --help) ]]; then usage; exit 0; fi
if [[ $# -lt 1 ]]; then usage >&2; exit 2; fi
out=$1
shift
stages=("$@")
[[ ${#stages[@]} -gt 0 ]] || stages=(scaling-100 plain-50 dagger scaling-25 scaling-200)
for stage in "${stages[@]}"; do
  case $stage in
    dart | scaling-100 | plain-50 | dagger | scaling-25 | scaling-200) ;;
    *) echo "recipes_queue.sh: unknown stage '$stage'; known: dart scaling-100 plain-50 dagger scaling-25 scaling-200" >&2; exit 2 ;;
  esac
done
vtb() { uv run vtb "$@"; }
tasks=(pump_bottle insert_plug)
for stage in "${stages[@]}"; do
  echo "== $stage ($(date -u +%FT%TZ))"
  case $stage in
    dart)
      for t in "${tasks[@]}" flip_rocker_switch; do
        vtb recipe --task "$t" --demos 50 --disturb approach:0.0075,press:0.3 --out "$out"
      done ;;
    scaling-100 | scaling-25 | scaling-200)
      for t in "${tasks[@]}"; do
        vtb recipe --task "$t" --demos "${stage#scaling-}" --methods backbone vt-bridge --out "$out"
      done ;;
    plain-50)  # every method: DAgger's round 0, and the study's cell run again
      for t in "${tasks[@]}"; do vtb recipe --task "$t" --demos 50 --out "$out"; done ;;
    dagger)
      mkdir -p "$out/dagger-operator"  # vtb dagger --out wants its parent to exist
      for t in "${tasks[@]}"; do
        kept="kept/dagger-operator/$t"  # committed as each round ends: goes on elsewhere
        # round 0: trained here unless kept (the loop then restores its policy and demos)
        [[ -d $kept/round_0 ]] || vtb recipe --task "$t" --demos 50 --out "$out"
        vtb dagger --labeller operator --task "$t" --from "$out/demos-50/$t" --retrain both \
          --rounds 3 --episodes 20 --out "$out/dagger-operator/$t" --quiet --keep "$kept"
        # round 0's evaluations: seconds when there; on a restored round 0, the refiner's
        # training and the three evaluations (the backbone and adapter are kept)
        vtb recipe --task "$t" --demos 50 --out "$out"
      done ;;
  esac
done
echo "== done ($(date -u +%FT%TZ))"
