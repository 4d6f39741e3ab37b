#!/bin/sh
# Runs pvbatch under its own Xvfb, up to 3 times: about 4% of X connections fail on these
# machines and pvbatch opens several (BUILD-NOTES, "X on this kind of machine"), so one run in
# ten dies for no reason of ours. Exit status 2 is the script's own "a value is wrong", which
# no retry can fix.
attempt=1
while :; do
  xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch "$@"
  status=$?
  if [ "$status" -eq 0 ] || [ "$status" -eq 2 ] || [ "$attempt" -ge 3 ]; then
    exit "$status"
  fi
  echo "run_pvbatch.sh: attempt $attempt ended with status $status; trying again" >&2
  attempt=$((attempt + 1))
done
