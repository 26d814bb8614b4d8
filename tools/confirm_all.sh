#!/usr/bin/env bash
# The pre-registered confirmatory run, every RL section in the issue's order: the paper's own
# protocol first (claims 1 and 4 are its claims under its set-up), then ours. One sweep at a
# time; each resumes from the cache and its population checkpoints, so rerun it after any
# interruption:
#   setsid nohup tools/confirm_all.sh >/dev/null 2>&1 &
# Logs (committed with the results, the record of each sweep's wall time and the machine's load):
# data/preregistration/run/log (each sweep's start and end), <section>-<protocol>.log (each unit's
# start and end) and load (/proc/loadavg every 5 minutes while the run lives).
set -u
cd "$(dirname "$0")/.."
logs=${RENAISSANCE_CONFIRM_LOGS:-data/preregistration/run}
mkdir -p "$logs"
export RENAISSANCE_PROGRESS=0
(while true; do echo "$(date -u +%FT%TZ) $(cat /proc/loadavg)" >> "$logs/load"; sleep 300; done) &
sampler=$!
trap 'kill $sampler 2>/dev/null' EXIT
for protocol in published ours; do
  for section in halfcheetah reacher walker2d fetchreach; do
    echo "=== $(date -u +%FT%TZ) start $section $protocol" >> "$logs/log"
    .venv/bin/python -m renaissance confirm "$section" --protocol "$protocol" --max-population 16 \
      >> "$logs/$section-$protocol.log" 2>&1
    echo "=== $(date -u +%FT%TZ) end $section $protocol rc=$?" >> "$logs/log"
  done
done
