#!/usr/bin/env bash
# granmix shear interrupted and resumed ends with the same summary.json (less `performance` and
# `files`) as an uninterrupted run, bit for bit (one thread).
#   bash shear_interrupts.sh GRANMIX sigkill   SIGKILL at >= 10 random points, one aimed at a checkpoint
#                                              write (checkpoints every 0.02 strain), resume after each
#   bash shear_interrupts.sh GRANMIX sigint    SIGINT: exit 1, one "checkpoint written ... --resume" line,
#   bash shear_interrupts.sh GRANMIX sigterm   a checkpoint, no summary; the resumed run completes
# The kill times come from $RANDOM seeded with GRANMIX_KILL_SEED (default 7), printed for replay.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
granmix=$(realpath "$1")
mode=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
kills_required=10
args=(-I 0.2 --grains 12x12 --strain 4 --transient-strain 0.5 --preparation-time 5 --seed 3
      --checkpoint-every 0.02 --quiet)
fail() { echo "FAIL: $*"; exit 1; }

now() { date +%s.%N; }
# Arithmetic on decimals with awk (part of every Debian base system; bc is not).
calc() { awk "BEGIN { printf \"%.3f\", $* }"; }
# The uninterrupted reference, timed: its length and the time to its first checkpoint (start-up)
# scale the kill times, so the test adapts to a loaded machine.
start=$(now)
"$granmix" shear "${args[@]}" --out "$work/straight" >/dev/null &
pid=$!
until [[ -f $work/straight/checkpoint.h5 ]] || ! kill -0 "$pid" 2>/dev/null; do sleep 0.005; done
startup_s=$(calc "$(now) - $start")
wait "$pid" || fail "uninterrupted run failed"
reference_s=$(calc "$(now) - $start")
echo "uninterrupted run: ${reference_s} s, first checkpoint after ${startup_s} s"

finished() { [[ -f $work/run/summary.json ]]; }
# Continues the run in $work/run in the background: resume from its checkpoint, or start it afresh
# (with --force) when it was killed before its first checkpoint.
launch() {
  if [[ -f $work/run/checkpoint.h5 ]]; then
    "$granmix" shear --resume "$work/run" --quiet >>"$work/log" 2>&1 &
  else
    "$granmix" shear "${args[@]}" --out "$work/run" --force >>"$work/log" 2>&1 &
  fi
  pid=$!
}
temporaries() { compgen -G "$work/run/checkpoint.h5.tmp.*" | wc -l; }
# The partial checkpoint a process killed while writing leaves behind (write_file_atomically names
# it after the writer's pid; a resume removes such files).
partial_of() { [[ -f $work/run/checkpoint.h5.tmp.$1 ]]; }

compare_summaries() {
  /usr/bin/python3 "$here/../tools/same_summary.py" "$work/straight/summary.json" "$work/run/summary.json" \
    "summary.json identical to the uninterrupted run's (performance and files excluded)"
}

case $mode in
sigkill)
  RANDOM=${GRANMIX_KILL_SEED:-7}
  echo "kill seed ${GRANMIX_KILL_SEED:-7}"
  # Each segment runs start-up (or a resume's load) + a random 0 .. reference/30 before the kill, so the
  # kills spread over preparation and shearing, and ten segments together cover about a sixth of the run.
  startup_ms=$(calc "$startup_s * 1000" | cut -d. -f1)
  resume_startup_ms=30  # process start and checkpoint load of this small cell
  spread_ms=$(calc "$reference_s * 1000 / 30" | cut -d. -f1)
  ((spread_ms < 20)) && spread_ms=20
  kills=0 during_write=0 restarts=0 aimed=0
  # Random kills, then aimed ones until one has landed in a checkpoint write (at most 60 aimed: a write
  # of this small cell takes about a millisecond, so an aimed kill often arrives just after it).
  while ((kills < kills_required || (during_write == 0 && aimed < 60))); do
    launch
    if ((kills >= kills_required - 1)); then
      aimed=$((aimed + 1))
      # Aimed kill: wait until this process is writing a checkpoint (its temporary exists), then kill.
      # The poll uses only shell builtins (test, kill -0), no forks, so it reacts within microseconds.
      for _ in $(seq 1 200000); do
        partial_of "$pid" && break
        kill -0 "$pid" 2>/dev/null || break
      done
    else
      # A fresh start first prepares the packing (start-up); a resume is shearing within milliseconds.
      base_ms=$startup_ms
      [[ -f $work/run/checkpoint.h5 ]] && base_ms=$resume_startup_ms
      sleep "$(calc "($base_ms + $RANDOM % $spread_ms) / 1000")"
    fi
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    finished && fail "the run finished after $kills kills; make it longer"
    kills=$((kills + 1))
    partial_of "$pid" && during_write=$((during_write + 1))
    [[ -f $work/run/checkpoint.h5 ]] || restarts=$((restarts + 1))
  done
  "$granmix" shear --resume "$work/run" --quiet >>"$work/log" 2>&1 || fail "final resume failed: $(tail -1 "$work/log")"
  (($(temporaries) == 0)) || fail "the resumed run left $(temporaries) partial checkpoint(s) behind"
  out=$("$granmix" shear --resume "$work/run" 2>&1) || fail "resuming the finished run failed: $out"
  [[ $out == *"already finished"* ]] || fail "resuming the finished run did not say so: $out"
  echo "$kills SIGKILLs, $during_write during a checkpoint write (a partial checkpoint.h5.tmp left behind)," \
       "$restarts before the first checkpoint (restarted)"
  ((during_write >= 1)) || fail "no kill landed in a checkpoint write"
  ;;
sigint|sigterm)
  signal=${mode#sig}
  signal=${signal^^}
  launch
  # Wait until the run is shearing (a checkpoint exists), then ask it to stop.
  for _ in $(seq 1 2000); do [[ -f $work/run/checkpoint.h5 ]] && break; sleep 0.01; done
  sleep "$(calc "$reference_s * 0.5")"   # well into the shearing
  kill -s "$signal" "$pid"
  wait "$pid"
  rc=$?
  finished && fail "the run finished before SIG$signal arrived; make it longer"
  ((rc == 1)) || fail "SIG$signal: exit code $rc, expected 1"
  message=$(grep -c "checkpoint written, continue with: granmix shear --resume" "$work/log")
  ((message == 1)) || fail "SIG$signal: no resume message; log: $(cat "$work/log")"
  (($(temporaries) == 0)) || fail "SIG$signal left a temporary checkpoint"
  echo "SIG$signal: exit 1, message: $(tail -1 "$work/log")"
  "$granmix" shear --resume "$work/run" --quiet >>"$work/log" 2>&1 || fail "resume after SIG$signal failed"
  ;;
*) fail "mode must be sigkill, sigint or sigterm" ;;
esac
compare_summaries || fail "resumed summary differs"
