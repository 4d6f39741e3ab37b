#!/bin/sh
# Runs a windowed test program under its own Xvfb, up to 3 times: about 4% of X connections fail
# on these machines (BUILD-NOTES), which kills a Qt program before its first test. A real test
# failure fails every attempt; CTest reads the "Totals" line of the attempt that passed. The
# search for a free display starts at a number of this process's own (-n), so that tests started
# together do not race for the same one (tests/vtkfilters/run_pvbatch.sh).
attempt=1
while :; do
  xvfb-run -a -n $((100 + ($$ + 997 * attempt) % 30000)) -s "-screen 0 1600x1200x24" "$@"
  status=$?
  if [ "$status" -eq 0 ] || [ "$attempt" -ge 3 ]; then
    exit "$status"
  fi
  echo "run_under_xvfb.sh: attempt $attempt ended with status $status; trying again" >&2
  attempt=$((attempt + 1))
done
