# Sourced by the background scripts (tools/confirm_all.sh, tools/run_logged.sh):
#   sample_load FILE
# appends "<UTC time> <the line of /proc/loadavg>" to FILE now and every 5 minutes until the script
# exits, so a run's wall time can be read beside how busy the machine was.
sample_load() {
  (while true; do echo "$(date -u +%FT%TZ) $(cat /proc/loadavg)" >> "$1"; sleep 300; done) &
  _load_sampler=$!
  trap 'kill $_load_sampler 2>/dev/null' EXIT
}
