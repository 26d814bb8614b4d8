#!/usr/bin/env bash
# One background job of the skill section, logged: tools/run_logged.sh LOG MODULE [ARGS...] runs
# `.venv/bin/python -m MODULE ARGS...` with its output appended to data/skill/run/LOG between a
# dated start and end line, and samples /proc/loadavg into data/skill/run/load every 5 minutes while
# it runs (timings beside other work are distorted: the load says how much). Used by
# tools/skill_pilot.sh and tools/skill_section.sh.
set -u
cd "$(dirname "$0")/.."
log=$1
shift
logs=data/skill/run
mkdir -p "$logs"
export RENAISSANCE_PROGRESS=0
. tools/load_sampler.sh
sample_load "$logs/load"
echo "=== $(date -u +%FT%TZ) start" >> "$logs/$log"
.venv/bin/python -m "$@" >> "$logs/$log" 2>&1
echo "=== $(date -u +%FT%TZ) end rc=$?" >> "$logs/$log"
