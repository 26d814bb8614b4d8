#!/usr/bin/env bash
# The parents-only budget pilot of "Parents that have the skill" (renaissance.paper.skill), in the
# background, resumable (finished parents and snapshots are kept; a unit in flight resumes from
# its checkpoint):
#   setsid nohup tools/skill_pilot.sh >/dev/null 2>&1 &
# The rule's fallback (VecNormalize), once the first pilot chose no budget:
#   setsid nohup tools/skill_pilot.sh --normalize >/dev/null 2>&1 &
# Logs, committed with the snapshots: data/skill/run/pilot.log (each unit's start and end, the
# rule's reading at the end) and load (/proc/loadavg every 5 minutes while the pilot runs).
exec "$(dirname "$0")/run_logged.sh" pilot.log renaissance.paper.skill pilot "$@"
