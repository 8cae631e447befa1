#!/usr/bin/env bash
# Writes ironfit's bash completion: packaging/ironfit.bash-completion with its tables (the
# commands, each command's flags, the sensors) filled in from what the built binary prints for
# `ironfit help` and `ironfit sensors`, so that the completion cannot drift from the command.
# packaging/CMakeLists.txt runs it at build time:
#   packaging/make_completion.sh BUILD/ironfit packaging/ironfit.bash-completion OUT/ironfit
# A command's flags are the --names in its "NAME flags:" block of `ironfit help` (outside
# `quotes` and parentheses, which mention other commands' flags), its usage line, and those
# of the paragraphs after the blocks (--minloglevel); a block that says "the flags of fit"
# gets all of fit's, one that says "the quality gates of fit" fit's gate flags (the flags on
# the lines of fit's block from "quality gates" on).
set -euo pipefail

if [ $# -ne 3 ]; then
  echo "usage: $0 IRONFIT_BINARY TEMPLATE OUTPUT" >&2
  exit 2
fi
binary=$1
template=$2
output=$3

help_text=$("$binary" help)
sensors_text=$("$binary" sensors)

table=$(printf '%s\n' "$help_text" | LC_ALL=C awk '
# Appends the flags of text (name, or name=METAVAR when it takes a value) to flags[command],
# once each by name; a form with a value wins over one without.
function add_flags(command, text,    token, name) {
  gsub(/`[^`]*`/, " ", text)
  while (gsub(/\([^()]*\)/, " ", text)) {}
  while (match(text, /--[a-z][a-z0-9_]*(=[^ ]*)?/)) {
    token = substr(text, RSTART, RLENGTH)
    text = substr(text, RSTART + RLENGTH)
    sub(/,$/, "", token)
    name = token
    sub(/=.*/, "", name)
    if (!((command, name) in seen)) {
      seen[command, name] = token
      order[command] = order[command] " " name
    } else if (seen[command, name] !~ /=/ && token ~ /=/) {
      seen[command, name] = token
    }
  }
}
function flag_list(command,    n, names, i, out) {
  n = split(order[command], names, " ")
  out = ""
  for (i = 1; i <= n; i++) out = out (out == "" ? "" : " ") seen[command, names[i]]
  return out
}
/^usage:$/ { part = "usage"; next }
/^[a-z]+ flags:$/ {
  part = "flags"
  command = $1
  commands[++ncommands] = command
  in_gates = 0
  next
}
/^$/ { part = ""; next }
# The usage without its description (at column 36 when it fits on the line).
part == "usage" && /^  ironfit [a-z]+/ {
  usage_of[$2] = length($0) > 36 && substr($0, 35, 2) == "  " ? substr($0, 1, 34) : $0
  next
}
part == "flags" {
  block[command] = block[command] " " $0
  if ($0 ~ /quality gates/) in_gates = 1
  else if ($0 !~ /--/) in_gates = 0
  # Not "with --location:", a condition on the gates after it.
  if (in_gates) { line = $0; gsub(/--[a-z0-9_]+:/, " ", line); gates[command] = gates[command] " " line }
  next
}
part == "" && NR > 1 { trailer = trailer " " $0 }
END {
  if (ncommands < 2) {
    print "make_completion: ironfit help is not in the expected layout" > "/dev/stderr"
    exit 1
  }
  for (c = 1; c <= ncommands; c++) {
    command = commands[c]
    add_flags(command, block[command])
    add_flags(command, usage_of[command])
  }
  for (c = 1; c <= ncommands; c++) {
    command = commands[c]
    for (o = 1; o <= ncommands; o++) {
      other = commands[o]
      if (index(block[command], "the flags of " other)) add_flags(command, block[other])
      if (index(block[command], "quality gates of " other)) add_flags(command, gates[other])
    }
    add_flags(command, trailer " --help")
  }
  # gflags has one flag of a name for all the commands: one that takes a value in one command
  # takes it in all ("--columns, --imu_column ... as for fit").
  for (key in seen) {
    split(key, parts, SUBSEP)
    if (seen[key] ~ /=/) valued[parts[2]] = seen[key]
  }
  for (key in seen) {
    split(key, parts, SUBSEP)
    if (seen[key] !~ /=/ && parts[2] in valued) seen[key] = valued[parts[2]]
  }
  line = "help"
  for (c = ncommands; c >= 1; c--) line = commands[c] " " line
  print "_ironfit_commands=\"" line "\""
  print "_ironfit_flags_of() {"
  print "  case $1 in"
  for (c = 1; c <= ncommands; c++) {
    printf "    %s) echo \"%s\" ;;\n", commands[c], flag_list(commands[c])
  }
  print "  esac"
  print "}"
  # A command whose usage names a file in capitals (SAMPLES.csv) takes files as arguments.
  files = ""
  for (c = 1; c <= ncommands; c++) {
    n = split(usage_of[commands[c]], words, " ")
    for (i = 3; i <= n; i++) if (words[i] ~ /^[A-Z]/) { files = files "|" commands[c]; break }
  }
  print "_ironfit_takes_files() {"
  print "  case $1 in"
  if (files != "") print "    " substr(files, 2) ") return 0 ;;"
  print "  esac"
  print "  return 1"
  print "}"
}
')

# `ironfit sensors`: a header, then a row per sensor and range; a sensor's first row has its
# name in the first column and its aliases ("mpu9250, mpu9255" or "-") in the second.
sensors=$(printf '%s\n' "$sensors_text" | LC_ALL=C awk '
NR == 1 { from = index($0, "aliases"); to = index($0, "range"); next }
/^$/ { exit }  # the notes under the table
/^[a-z0-9]/ {
  aliases = substr($0, from, to - from)
  gsub(/[,-]/, " ", aliases)
  line = line " " $1 " " aliases
}
END {
  if (from == 0 || to <= from || line == "") {
    print "make_completion: ironfit sensors is not in the expected layout" > "/dev/stderr"
    exit 1
  }
  gsub(/  +/, " ", line)
  sub(/^ /, "", line)
  sub(/ $/, "", line)
  print "_ironfit_sensors=\"" line "\""
}
')

generated="# Generated from \`ironfit help\` and \`ironfit sensors\` by packaging/make_completion.sh.
$table
$sensors"
marker="# @IRONFIT_GENERATED_TABLES@"
grep -qxF "$marker" "$template" || { echo "make_completion: no '$marker' line in $template" >&2; exit 1; }
mkdir -p "$(dirname "$output")"
while IFS= read -r line; do
  if [ "$line" = "$marker" ]; then
    printf '%s\n' "$generated"
  else
    printf '%s\n' "$line"
  fi
done <"$template" >"$output.tmp"
bash -n "$output.tmp"
mv "$output.tmp" "$output"
