#!/usr/bin/env bash
# The pre-registered confirmatory run, every RL section in the issue's order: the paper's own
# protocol first (claims 1 and 4 are its claims under its set-up), then ours. One sweep at a
# time; each resumes from the cache and its population checkpoints, so rerun it after any
# interruption:
#   setsid nohup tools/confirm_all.sh >/dev/null 2>&1 &
# Logs (committed with the results, the record of each sweep's wall time and the machine's load):
# data/preregistration/run/log (each sweep's start and end), <section>-<protocol>.log (each unit's
# start and end) and load (/proc/loadavg every 5 minutes while the run lives).
# When a sweep ends well, its task's manifest is rewritten and its section's notebook and 06 are
# re-executed at full scale (notebooks.log), so the working tree holds what to commit; a sweep
# that was already finished leaves them alone.
set -u
cd "$(dirname "$0")/.."
logs=${RENAISSANCE_CONFIRM_LOGS:-data/preregistration/run}
mkdir -p "$logs"
export RENAISSANCE_PROGRESS=0
. tools/load_sampler.sh
sample_load "$logs/load"

refresh() {  # $1: section. The manifest, then the section's notebook and 06, re-executed.
  {
    echo "=== $(date -u +%FT%TZ) refresh $1"
    .venv/bin/python -m renaissance manifest "data/results/$1/full"
    for notebook in notebooks/0?_"$1".py notebooks/06_paper.py; do
      RENAISSANCE_SCALE=full .venv/bin/python tools/execute_notebook.py "$notebook" || echo "FAILED: $notebook"
    done
  } >> "$logs/notebooks.log" 2>&1
}

for protocol in published ours; do
  for section in halfcheetah reacher walker2d fetchreach; do
    echo "=== $(date -u +%FT%TZ) start $section $protocol" >> "$logs/log"
    started=$(date +%s)
    .venv/bin/python -m renaissance confirm "$section" --protocol "$protocol" --max-population 16 \
      >> "$logs/$section-$protocol.log" 2>&1
    rc=$?
    echo "=== $(date -u +%FT%TZ) end $section $protocol rc=$rc" >> "$logs/log"
    # a sweep that trained something (more than a minute) and ended well: refresh what it changed
    if [ "$rc" = 0 ] && [ $(( $(date +%s) - started )) -gt 60 ]; then refresh "$section"; fi
  done
done
