#!/bin/sh
# Runs pvbatch under its own Xvfb, up to 5 times, 2 s apart: about 4% of X connections fail on these
# machines and pvbatch opens several (BUILD-NOTES, "X on this kind of machine"), so one run in
# ten dies for no reason of ours. Exit status 2 is the script's own "a value is wrong", which
# no retry can fix. The search for a free display starts at a number of this process's own
# (-n): from the same 99, two tests started together picked one display and one of them talked to
# the other's server without its cookie ("bad X server connection"), on every retry.
attempt=1
while :; do
  xvfb-run -a -n $((100 + ($$ + 997 * attempt) % 30000)) -s "-screen 0 1280x1024x24" pvbatch "$@"
  status=$?
  if [ "$status" -eq 0 ] || [ "$status" -eq 2 ] || [ "$attempt" -ge 5 ]; then
    exit "$status"
  fi
  echo "run_pvbatch.sh: attempt $attempt ended with status $status; trying again" >&2
  sleep 2
  attempt=$((attempt + 1))
done
