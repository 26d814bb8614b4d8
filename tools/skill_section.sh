#!/usr/bin/env bash
# The arms of "Parents that have the skill" (renaissance.paper.skill_run), in the background, once a
# pilot has chosen B: the first half of the plan's seeds, the blinded re-estimation
# (data/preregistration/skill-reestimation.json: commit it before any second-stage result), then the
# rest. Resumable like every sweep (finished jobs are kept, a unit in flight resumes from its checkpoint):
#   setsid nohup tools/skill_section.sh >/dev/null 2>&1 &
# Logs, committed with the results: data/skill/run/section.log (each stage's start and cost, each
# unit's start and end) and load (/proc/loadavg every 5 minutes while it runs).
exec "$(dirname "$0")/run_logged.sh" section.log renaissance.paper.skill_run run "$@"
