#!/usr/bin/env bash
# The command line of gridtrace, to Unix conventions (host/gt_cli.h):
# --help and --version on stdout with status 0 for the tool and every
# command; a wrong option or value is exactly one line on stderr naming it
# with the hint "try 'gridtrace CMD --help'", status 2, and no output
# file; the exit statuses of gridtrace(1); every option of the option
# tables (build/tests/test_cli --list) accepted by the tool, listed by its
# --help and described in docs/gridtrace.1, which renders without a
# warning.
# Prints "PASS name" / "FAIL name: why" per case (counted by tests/run.sh).
set -u
. "$(dirname "$0")/../tools/testlib.sh"
GTREF=${GTREF:-$B/gridtrace-reference}
MAN=docs/gridtrace.1
COMMANDS="render analyze preview crosscheck array nodes"
OPTIONS=$T/options.txt

if ! "$B/tests/test_cli" --list >"$OPTIONS" || [ "$(wc -l <"$OPTIONS")" -lt 40 ]; then
  fail option_list "$B/tests/test_cli --list gave $(wc -l <"$OPTIONS") options"
  exit 1
fi

# --- --help and --version: stdout, nothing on stderr, status 0 ---
help_and_version() {
  local bad="" version
  # the tool's own answer (test_cli.c checks it against GT_VERSION); every
  # command gives the same
  version=$($GT --version | head -1)
  case $version in
  "gridtrace "[0-9]*.[0-9]*) ;;
  *) bad="$bad [gridtrace --version: '$version']" ;;
  esac
  for cmd in "" $COMMANDS; do
    for opt in --help -h --version; do
      # shellcheck disable=SC2086
      $GT $cmd $opt >"$T/out" 2>"$T/err"
      local rc=$? first
      first=$(head -1 "$T/out")
      if [ $rc -ne 0 ] || [ -s "$T/err" ]; then
        bad="$bad [${cmd:-gridtrace} $opt: status $rc, stderr '$(head -1 "$T/err")']"
      elif [ "$opt" = --version ] && [ "$first" != "$version" ]; then
        bad="$bad [${cmd:-gridtrace} --version: '$first']"
      elif [ "$opt" != --version ] && [ -n "$cmd" ] &&
        [ "${first#usage: gridtrace $cmd }" = "$first" ]; then
        bad="$bad [$cmd $opt: '$first']"
      elif [ "$opt" != --version ] && [ -z "$cmd" ] && ! grep -q "gridtrace render " "$T/out"; then
        bad="$bad [gridtrace $opt lists no commands]"
      fi
    done
  done
  # the reference build says which it is
  $GTREF --version 2>&1 | grep -q "double-precision reference build" || bad="$bad [reference]"
  $GT --version | grep -q "fixed-point build" || bad="$bad [fixed-point]"
  [ -z "$bad" ] && pass help_and_version || fail help_and_version "$bad"
}

# expect_one_line LABEL STATUS WANT CMD ARGS...: the tool ends with STATUS,
# prints nothing on stdout and exactly one line on stderr that contains
# WANT (and, for status 2 on an option, the hint), and writes no $T/out.png
expect_one_line() {
  local label=$1 want_rc=$2 want=$3 cmd=$4
  shift 4
  rm -f "$T/out.png" "$T/out.csv"
  $GT "$cmd" "$@" >"$T/stdout" 2>"$T/err"
  local rc=$? lines
  lines=$(wc -l <"$T/err")
  if [ $rc -ne "$want_rc" ]; then
    why="$why [$label: status $rc, want $want_rc: $(head -1 "$T/err")]"
  elif [ "$lines" -ne 1 ]; then
    why="$why [$label: $lines lines on stderr]"
  elif ! grep -qF -- "$want" "$T/err"; then
    why="$why [$label: '$(cat "$T/err")' lacks '$want']"
  elif [ -s "$T/stdout" ]; then
    why="$why [$label: wrote on stdout]"
  elif [ -e "$T/out.png" ] || [ -e "$T/out.csv" ]; then
    why="$why [$label: left an output file]"
  fi
}

# the required arguments of each command, so only the option under test is wrong
base_args() {
  case $1 in
  render | preview) echo "scenes/demo.nff -o $T/out.png" ;;
  crosscheck) echo "scenes/demo.nff --diff $T/out.png" ;;
  analyze) echo "--topology square --scene empty --n 2 --rays 8x8 --csv $T/out.csv" ;;
  array) echo "--array 2x2 --transport pty" ;;
  nodes) echo "--port /dev/null" ;;
  esac
}

# --- an unknown option: one line naming it and the hint, status 2 ---
bogus_option() {
  why=""
  for cmd in $COMMANDS; do
    # shellcheck disable=SC2046
    expect_one_line "$cmd --bogus" 2 "unknown option '--bogus'" "$cmd" $(base_args "$cmd") --bogus
    grep -qF "(try 'gridtrace $cmd --help')" "$T/err" || why="$why [$cmd: no hint: $(cat "$T/err")]"
    # shellcheck disable=SC2046
    expect_one_line "$cmd -x" 2 "unknown option '-x'" "$cmd" $(base_args "$cmd") -x
  done
  expect_one_line "gridtrace --bogus" 2 "unknown option '--bogus'" --bogus
  grep -qF "(try 'gridtrace --help')" "$T/err" || why="$why [tool: no hint: $(cat "$T/err")]"
  expect_one_line unknown_command 2 "unknown command 'frobnicate'" frobnicate
  [ -z "$why" ] && pass bogus_option || fail bogus_option "$why"
}

# --- bad values, and options that do not go together: one line, status 2 ---
bad_values() {
  why=""
  local d=scenes/demo.nff
  while IFS='|' read -r want cmd args; do
    [ -z "$cmd" ] && continue
    # shellcheck disable=SC2086
    expect_one_line "$cmd $args" 2 "$want" "$cmd" $args
    grep -qF "(try 'gridtrace $cmd --help')" "$T/err" || why="$why [$cmd $args: no hint]"
  done <<EOF
--size '0x5'|render|$d -o $T/out.png --size 0x5
--array '11x11x11x'|render|$d -o $T/out.png --array 11x11x11x
--array '3x4': a square array|render|$d -o $T/out.png --array 3x4
--max-depth '0'|render|$d -o $T/out.png --max-depth 0
--max-depth '16'|render|$d -o $T/out.png --max-depth=16
--mailbox '100'|render|$d -o $T/out.png --mailbox 100
--node-ram 'abc'|render|$d -o $T/out.png --node-ram abc
--ambient ''|render|$d -o $T/out.png --ambient=
--fov '180'|render|$d -o $T/out.png --fov 180
--transport 'bus'|render|$d -o $T/out.png --transport bus
--seed is for --schedule random|render|$d -o $T/out.png --seed 5
--port lists 2 ports, but the array has 100 nodes|render|$d -o $T/out.png --transport serial --port a,b
-o needs a file name|render|$d -o
--stats needs a file name|render|$d -o $T/out.png --stats
option '--quiet' takes no value|render|$d -o $T/out.png --quiet=yes
option '--s' is ambiguous: --size, --stats, --schedule, --seed|render|$d -o $T/out.png --s 3
unexpected argument 'two.nff'|render|$d two.nff -o $T/out.png
render needs -o OUT.png|render|$d
render needs a scene file|render|-o $T/out.png
--size '0x5'|preview|$d -o $T/out.png --size 0x5
--size '0x5'|crosscheck|$d --size 0x5 --diff $T/out.png
--max-depth '0'|analyze|--topology square --scene empty --n 2 --rays 8x8 --max-depth 0 --csv $T/out.csv
--n '0'|analyze|--topology square --scene empty --n 0 --rays 8x8 --csv $T/out.csv
--n 41: a cubic array|analyze|--topology cubic --scene empty --n 41 --rays 8x8 --csv $T/out.csv
--timing '68020'|analyze|--topology square --scene empty --n 2 --rays 8x8 --timing 68020 --csv $T/out.csv
--baud is for --timing 68000|analyze|--topology square --scene empty --n 2 --rays 8x8 --baud 9600 --csv $T/out.csv
--rays 8x8: the array of --n 9|analyze|--topology square --scene empty --n 9 --rays 8x8 --timing 68000 --csv $T/out.csv
--array '2x3'|array|--array 2x3 --transport pty
--fault-rate '2'|array|--array 2x2 --transport pty --fault-rate 2
--timeout '0'|nodes|--port /dev/null --timeout 0
EOF
  [ -z "$why" ] && pass bad_values || fail bad_values "$why"
}

# --- a scene that is not there: invalid input, status 2, one line ---
missing_scene() {
  why=""
  local none=$T/none.nff
  expect_one_line render 2 "$none: cannot open" render "$none" -o "$T/out.png" --quiet
  expect_one_line preview 2 "$none: cannot open" preview "$none" -o "$T/out.png" --quiet
  expect_one_line crosscheck 2 "$none: cannot open" crosscheck "$none" --diff "$T/out.png"
  expect_one_line analyze 2 "$none: cannot open" analyze --topology square --scene "$none" \
    --n 2 --rays 8x8 --csv "$T/out.csv"
  expect_one_line obj 2 "$T/none.obj: cannot open" render "$T/none.obj" -o "$T/out.png" --quiet
  [ -z "$why" ] && pass missing_scene || fail missing_scene "$why"
}

# --- outputs that cannot be written are refused before the work ---
# (a frame can take minutes). The hung node of --freeze-node 4@0 would end
# the render with "does not answer": the output's message instead shows
# that the check came first. Two outputs at one path are invalid input.
outputs_checked_first() {
  why=""
  local no=$T/no/such
  local r="render scenes/demo.nff --array 3x3 --size 16x16 --quiet --freeze-node 4@0"
  # shellcheck disable=SC2086
  {
    expect_one_line out 1 "$no/x.png: cannot create: No such file or directory" $r -o "$no/x.png"
    expect_one_line out_dir 1 "$T: cannot create: Is a directory" $r -o "$T"
    expect_one_line stats 1 "$no/s.json: cannot create" $r -o "$T/out.png" --stats "$no/s.json"
    expect_one_line heatmap 1 "$no/h.png: cannot create" $r -o "$T/out.png" --heatmap "$no/h.png"
    expect_one_line timeline 1 "$no/t.png: cannot create" $r -o "$T/out.png" --timeline "$no/t.png"
    expect_one_line same_path 2 "$T/out.png: both -o and --heatmap would be written there" \
      $r -o "$T/out.png" --heatmap "$T/out.png"
  }
  expect_one_line preview 1 "$no/p.png: cannot create" preview scenes/demo.nff -o "$no/p.png"
  expect_one_line crosscheck 1 "$no/d.png: cannot create" crosscheck scenes/demo.nff \
    --diff "$no/d.png"
  expect_one_line analyze 1 "$no/a.csv: cannot create" analyze --topology square \
    --scene scenes/demo.nff --n 2 --rays 8x8 --csv "$no/a.csv"
  expect_one_line analyze_same 2 "$T/out.csv: both --csv and --plot would be written there" \
    analyze --topology square --scene scenes/demo.nff --n 2 --rays 8x8 --csv "$T/out.csv" \
    --plot "$T/out.csv"
  # the probe leaves nothing behind, and a writable path still renders
  $GT render scenes/demo.nff -o "$T/ok.png" --array 2x2 --size 8x8 --quiet 2>>"$T/err" ||
    why="$why [a writable -o failed: $(head -c 200 "$T/err")]"
  local left
  left=$(find "$T" -name '*.tmp*' | head -3)
  [ -z "$left" ] || why="$why [temporary files left: $left]"
  [ -z "$why" ] && pass outputs_checked_first || fail outputs_checked_first "$why"
}

# --- no command: the usage on stderr, status 2 ---
no_command() {
  $GT >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -eq 2 ] && [ ! -s "$T/out" ] && grep -q "^usage: gridtrace COMMAND" "$T/err"; then
    pass no_command
  else
    fail no_command "status $rc, stdout $(wc -c <"$T/out") bytes"
  fi
}

# --- spellings: --opt=value, -oFILE, abbreviations and "--" read alike ---
spellings() {
  local a=(--array 2x2 --size 16x16 --quiet)
  if $GT render scenes/demo.nff -o "$T/a.png" "${a[@]}" &&
    $GT render --array=2x2 --size=16x16 --qui -o"$T/b.png" -- scenes/demo.nff &&
    $GT render --arr 2x2 --output "$T/c.png" --si 16x16 scenes/demo.nff --quiet; then
    if cmp -s "$T/a.png" "$T/b.png" && cmp -s "$T/a.png" "$T/c.png"; then
      pass spellings
    else
      fail spellings "the three spellings rendered different pictures"
    fi
  else
    fail spellings "a spelling was refused"
  fi
}

# --- every option in the tables is one the tool takes ---
options_accepted() {
  local bad="" n=0
  while read -r cmd opt value short; do
    [ "$cmd" = - ] || [ "$opt" = help ] || [ "$opt" = version ] && continue
    local args=("$cmd" "--$opt")
    [ "$value" = 1 ] && args+=(x)
    timeout 30 "$GT" "${args[@]}" >/dev/null 2>"$T/err" </dev/null
    if grep -qE "unknown option|ambiguous|takes no value" "$T/err"; then
      bad="$bad [${args[*]}: $(head -1 "$T/err")]"
    fi
    if [ "$short" != - ]; then
      args[1]=-$short
      timeout 30 "$GT" "${args[@]}" >/dev/null 2>"$T/err" </dev/null
      grep -qE "unknown option" "$T/err" && bad="$bad [${args[*]}: $(head -1 "$T/err")]"
    fi
    n=$((n + 1))
  done <"$OPTIONS"
  [ -z "$bad" ] && pass "options_accepted ($n options)" || fail options_accepted "$bad"
}

# --- every option in the tables is in its command's --help ---
help_lists_options() {
  local bad=""
  while read -r cmd opt value short; do
    local c=$cmd
    [ "$c" = - ] && c=""
    # shellcheck disable=SC2086
    $GT $c --help >"$T/help"
    grep -qE -- "(^| )--$opt( |,|\$)" "$T/help" || bad="$bad [${c:-gridtrace} --$opt]"
    if [ "$short" != - ]; then
      grep -qE -- "-$short, --$opt" "$T/help" || bad="$bad [${c:-gridtrace} -$short]"
    fi
    : "$value"
  done <"$OPTIONS"
  [ -z "$bad" ] && pass help_lists_options || fail help_lists_options "missing:$bad"
}

# --- the man page: every option under its command, and nothing more ---
man_page_lists_options() {
  local r
  r=$("$PY" - "$MAN" "$OPTIONS" <<'EOF'
import re, sys
man = open(sys.argv[1]).read().split('\n')
table = {}
for line in open(sys.argv[2]):
    cmd, opt, value, short = line.split()
    table.setdefault(cmd, set()).add('--' + opt)
    if short != '-':
        table[cmd].add('-' + short)
# the option entries of each section: the tag line after .TP
entries, section, after_tp = {}, None, False
for line in man:
    if line.startswith('.SH '):
        section = '-' if line == '.SH OPTIONS' else None
    elif line.startswith('.SS ') and section != '-':
        section = line[4:].strip().strip('"')
    elif line == '.TP':
        after_tp = True
        continue
    elif after_tp and section and line.startswith('\\fB\\-'):
        for name in re.findall(r'\\fB((?:\\-)+[a-z0-9\\-]+)\\fR', line):
            entries.setdefault(section, set()).add(name.replace('\\-', '-'))
    after_tp = False
common = {'--help', '-h', '--version'}
bad = []
commands = set(table) - {'-'}
if set(entries) - {'-'} != commands:
    bad.append('sections %s, commands %s' % (sorted(set(entries) - {'-'}), sorted(commands)))
for cmd, opts in sorted(table.items()):
    documented = entries.get(cmd, set()) | (entries.get('-', set()) if cmd != '-' else set())
    for o in sorted(opts - documented):
        bad.append('%s %s not in the man page' % (cmd, o))
    extra = entries.get(cmd, set()) - opts
    if cmd != '-' and extra:
        bad.append('%s: the man page has %s, the tool does not' % (cmd, sorted(extra)))
if entries.get('-', set()) != common:
    bad.append('OPTIONS has %s' % sorted(entries.get('-', set())))
n = sum(len(v) for v in table.values())
print('ok %d' % n if not bad and n >= 40 else 'bad: ' + '; '.join(bad) if bad else 'only %d' % n)
EOF
  )
  case $r in
  ok*) pass "man_page_lists_options (${r#ok } spellings)" ;;
  *) fail man_page_lists_options "$r" ;;
  esac
}

# --- the man page renders without a warning ---
man_page_renders() {
  local out
  if ! command -v groff >/dev/null; then
    fail man_page_renders "groff missing (Debian package groff-base; make deps installs it)"
    return
  fi
  out=$(groff -man -Tutf8 -ww -z "$MAN" 2>&1)
  if [ $? -ne 0 ] || [ -n "$out" ]; then
    fail man_page_renders "groff: $out"
  elif command -v man >/dev/null && ! MANWIDTH=80 man -l "$MAN" >"$T/man.txt" 2>"$T/man.err"; then
    fail man_page_renders "man -l: $(head -1 "$T/man.err")"
  elif [ -s "$T/man.err" ]; then
    fail man_page_renders "man -l: $(head -1 "$T/man.err")"
  elif ! grep -q "EXIT STATUS" "$T/man.txt" && command -v man >/dev/null; then
    fail man_page_renders "no EXIT STATUS section in the rendered page"
  else
    pass man_page_renders
  fi
}

# --- library code returns GT_E* codes; only the command layer has exit statuses ---
no_exit_status_in_libraries() {
  local bad="" f
  for f in host/*.c sim/*.c protocol/*.c firmware/*.c; do
    case $f in
    host/main.c | host/gt_cmd_*.c | host/gt_cli.c | host/gt_options.c | host/gt_errors.c) continue ;;
    esac
    # gt_analyze.c: the library above, the analyze command below this line
    if awk '/^\/\* -+ gridtrace analyze -+ \*\/$/ { exit } /GT_EXIT_/ { found = 1; exit }
            END { exit !found }' "$f"; then
      bad="$bad $f"
    fi
  done
  [ -z "$bad" ] && pass no_exit_status_in_libraries ||
    fail no_exit_status_in_libraries "GT_EXIT_* in library code:$bad"
}

help_and_version
bogus_option
bad_values
missing_scene
outputs_checked_first
no_command
spellings
options_accepted
help_lists_options
man_page_lists_options
man_page_renders
no_exit_status_in_libraries
