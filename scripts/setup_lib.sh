# Step runner of scripts/setup.sh, sourced (kept apart so tests can drive it
# with fake steps). A step prints one line on the terminal with its time; what
# its tools print goes to a log file, shown only when the step fails.
#   setup_log_open DIR        start a log file DIR/setup-<UTC time>-<pid>.log
#   run_step I LABEL CURRENT ACTION
# CURRENT and ACTION are commands (usually function names). CURRENT succeeds
# when the step's inputs are unchanged: the step is skipped. Otherwise ACTION
# runs in a subshell under `set -euo pipefail`, its output appended to the log;
# run_step returns its exit status.
# Call run_step as a plain command, not inside `if` or `cmd || ...`: bash
# ignores `set -e` in everything such a context runs, so a failing command in
# ACTION would not stop it.
# Settings (environment): SETUP_TOTAL (steps shown as I/N), SETUP_VERBOSE=1
# (tools' output on the terminal too), SETUP_TAIL_LINES (log lines shown on a
# failure, 30), SETUP_DOT_SECONDS (a dot per this many seconds of a running
# step, 10).

SETUP_TOTAL="${SETUP_TOTAL:-?}"
SETUP_VERBOSE="${SETUP_VERBOSE:-0}"
SETUP_TAIL_LINES="${SETUP_TAIL_LINES:-30}"
SETUP_DOT_SECONDS="${SETUP_DOT_SECONDS:-10}"
SETUP_LOG="${SETUP_LOG:-/dev/null}"
SETUP_KEEP_LOGS="${SETUP_KEEP_LOGS:-10}"

# Microseconds since the epoch (bash 5's clock, no process started).
_setup_now_us() { local now="${EPOCHREALTIME/[.,]/}"; printf '%s' "$((10#$now))"; }

# Seconds since START_US, with one decimal: "41.2 s".
_setup_elapsed() {
  local tenths=$(( ($(_setup_now_us) - $1 + 50000) / 100000 ))
  printf '%d.%d s' "$((tenths / 10))" "$((tenths % 10))"
}

# Creates the log file and drops all but the newest SETUP_KEEP_LOGS of DIR.
setup_log_open() {
  local dir="$1" old
  mkdir -p "$dir"
  SETUP_LOG="$dir/setup-$(date -u +%Y%m%d-%H%M%S)-$$.log"
  : > "$SETUP_LOG"
  # Names sort by time; the newest are kept.
  while IFS= read -r old; do rm -f -- "$old"; done \
    < <(find "$dir" -maxdepth 1 -name 'setup-*.log' -print | sort -r | tail -n "+$((SETUP_KEEP_LOGS + 1))")
}

# Prints a dot per SETUP_DOT_SECONDS until sent SIGTERM (then it prints the
# dots due so far and ends), or until process PARENT is gone (a Ctrl-C ends
# the set-up, not this background loop).
_setup_dots() {
  local parent="$1" start dots=0
  start="$(_setup_now_us)"
  _setup_due_dots() {
    # from the clock, not from the polls: a loaded machine polls less often
    local due=$(( ($(_setup_now_us) - start) / (SETUP_DOT_SECONDS * 1000000) ))
    while (( dots < due )); do printf '.'; dots=$((dots + 1)); done
  }
  trap '_setup_due_dots; exit 0' TERM
  while sleep 0.25 </dev/null >/dev/null 2>&1 && kill -0 "$parent" 2>/dev/null; do
    _setup_due_dots
  done
}

# Runs ACTION in the foreground (so a Ctrl-C stops it), its output to the log
# (and to the terminal when verbose), with dots from a background loop.
# Leaves ACTION's exit status in _SETUP_STATUS. `set -e` is switched off only
# around the subshell, which switches it on for ACTION: catching the status
# with `|| ...` instead would make bash ignore `set -e` inside ACTION.
_setup_run_action() {
  local errexit=0 dots
  if [[ $- == *e* ]]; then errexit=1; fi
  if [[ "$SETUP_VERBOSE" == 1 ]]; then
    set +e
    ( set -euo pipefail; "$@" ) 2>&1 </dev/null | tee -a "$SETUP_LOG"
    _SETUP_STATUS="${PIPESTATUS[0]}"
  else
    _setup_dots "$BASHPID" &
    dots=$!
    set +e
    ( set -euo pipefail; "$@" ) >>"$SETUP_LOG" 2>&1 </dev/null
    _SETUP_STATUS=$?
    kill "$dots" 2>/dev/null
    wait "$dots" 2>/dev/null
  fi
  if (( errexit )); then set -e; fi
  return 0
}

# run_step I LABEL CURRENT ACTION: see the top of this file.
run_step() {
  local index="$1" label="$2" current="$3" start status
  shift 3
  start="$(_setup_now_us)"
  local line="[setup $index/$SETUP_TOTAL] $label"
  printf '\n==== %s (%s)\n' "$line" "$(date -u +%H:%M:%S)" >>"$SETUP_LOG"
  if "$current" >>"$SETUP_LOG" 2>&1 </dev/null; then
    printf '%s ... up to date, %s\n' "$line" "$(_setup_elapsed "$start")"
    echo "(up to date, skipped)" >>"$SETUP_LOG"
    return 0
  fi
  if [[ "$SETUP_VERBOSE" == 1 ]]; then printf '%s\n' "$line"; else printf '%s ...' "$line"; fi
  _setup_run_action "$@"
  status="$_SETUP_STATUS"
  if [[ "$SETUP_VERBOSE" == 1 ]]; then printf '%s ...' "$line"; fi
  if (( status == 0 )); then
    printf ' %s\n' "$(_setup_elapsed "$start")"
    return 0
  fi
  printf ' FAILED after %s (exit %s)\n' "$(_setup_elapsed "$start")" "$status"
  {
    if [[ "$SETUP_VERBOSE" != 1 ]]; then
      printf '[setup] the last %s lines of the log:\n' "$SETUP_TAIL_LINES"
      tail -n "$SETUP_TAIL_LINES" "$SETUP_LOG" | sed 's/^/  | /'
    fi
    printf '[setup] full log: %s\n' "$SETUP_LOG"
    printf '[setup] fix it and run the command again: finished steps are skipped.\n'
  } >&2
  return "$status"
}
