#!/usr/bin/env bash
# The pre-registered confirmatory run, every RL section in the issue's order: the paper's own
# protocol first (claims 1 and 4 are its claims under its set-up), then ours. One sweep at a
# time; each resumes from the cache and its population checkpoints, so rerun it after any
# interruption. Logs: /tmp/confirm/<section>-<protocol>.log and /tmp/confirm/log.
#   setsid nohup tools/confirm_all.sh >/dev/null 2>&1 &
set -u
cd "$(dirname "$0")/.."
mkdir -p /tmp/confirm
export RENAISSANCE_PROGRESS=0
for protocol in published ours; do
  for section in halfcheetah reacher walker2d fetchreach; do
    echo "=== $(date -u +%FT%TZ) start $section $protocol" >> /tmp/confirm/log
    .venv/bin/python -m renaissance confirm "$section" --protocol "$protocol" --max-population 16 \
      >> "/tmp/confirm/$section-$protocol.log" 2>&1
    echo "=== $(date -u +%FT%TZ) end $section $protocol rc=$?" >> /tmp/confirm/log
  done
done
