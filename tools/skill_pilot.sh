#!/usr/bin/env bash
# The parents-only budget pilot of "Parents that have the skill" (renaissance.paper.skill), in the
# background, resumable (finished parents and snapshots are kept; a unit in flight resumes from
# its checkpoint):
#   setsid nohup tools/skill_pilot.sh >/dev/null 2>&1 &
# The rule's fallback (VecNormalize), once the first pilot chose no budget:
#   setsid nohup tools/skill_pilot.sh --normalize >/dev/null 2>&1 &
# Logs, committed with the snapshots: data/skill/run/pilot.log (each unit's start and end, the
# rule's reading at the end) and load (/proc/loadavg every 5 minutes while the pilot runs).
set -u
cd "$(dirname "$0")/.."
logs=data/skill/run
mkdir -p "$logs"
export RENAISSANCE_PROGRESS=0
(while true; do echo "$(date -u +%FT%TZ) $(cat /proc/loadavg)" >> "$logs/load"; sleep 300; done) &
sampler=$!
trap 'kill $sampler 2>/dev/null' EXIT
echo "=== $(date -u +%FT%TZ) start" >> "$logs/pilot.log"
.venv/bin/python -m renaissance.paper.skill pilot "$@" >> "$logs/pilot.log" 2>&1
echo "=== $(date -u +%FT%TZ) end rc=$?" >> "$logs/pilot.log"
