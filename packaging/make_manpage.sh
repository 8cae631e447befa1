#!/usr/bin/env bash
# Writes the man page ironfit(1), gzipped, from what the built binary prints for `ironfit help`,
# so that the page cannot say other than the command itself (tools/commands.cc's table is the
# one source). packaging/CMakeLists.txt runs it at build time:
#   packaging/make_manpage.sh BUILD/ironfit OUT/ironfit.1.gz
# `ironfit help` is: a title line, the usage lines (description at column 36, or on the next
# line there), then "NAME flags:" blocks, then the exit status and diagnostics paragraphs.
# A flag line with a description becomes a tagged paragraph (man fills it to the terminal's
# width); any other line (prose, several flags on one line) is kept as a line of its own.
# SOURCE_DATE_EPOCH, if set, dates the page (reproducible builds); else today.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 IRONFIT_BINARY OUTPUT.1.gz" >&2
  exit 2
fi
binary=$1
output=$2

help_text=$("$binary" help)
date=$(date -u -d "@${SOURCE_DATE_EPOCH:-$(date +%s)}" +%Y-%m-%d)

page=$(printf '%s\n' "$help_text" | LC_ALL=C awk -v date="$date" '
# roff-escapes plain text: backslashes, hyphens (so that flags copy as ASCII "-"), quotes, and
# a leading dot or apostrophe (a request otherwise).
function esc(s) {
  gsub(/\\/, "\\e", s)
  gsub(/-/, "\\-", s)
  gsub(/'\''/, "\\(aq", s)
  gsub(/`/, "\\(ga", s)
  if (s ~ /^[.]/) s = "\\&" s
  return s
}
# esc(), with every flag name in bold.
function fmt(s,    out) {
  out = ""
  while (match(s, /--[a-z][a-z0-9_]*/)) {
    out = out esc(substr(s, 1, RSTART - 1)) "\\fB" esc(substr(s, RSTART, RLENGTH)) "\\fR"
    s = substr(s, RSTART + RLENGTH)
  }
  return out esc(s)
}
# Whether the rest of a flag line is its description: not more flags, nor a remark in
# parentheses on them ("--output=SAMPLES.csv (required)  --truth_output=...").
function is_description(s) {
  return s !~ /^[-( ]/ && s !~ /  +-/
}
# Splits a flag line (without its two-space indent) into tag[] and desc[] of entry n: the
# description follows the first run of 2+ spaces after which no flag follows, or column 23
# (the table'\''s description column) after a tag of one word. 0 if it has no description.
function split_flag(s, n,    rest, pos, head, tail) {
  rest = s
  pos = 0
  while (match(rest, /  +/)) {
    head = substr(s, 1, pos + RSTART - 1)
    tail = substr(rest, RSTART + RLENGTH)
    if (is_description(tail)) {
      tag[n] = head
      desc[n] = tail
      return 1
    }
    pos += RSTART + RLENGTH - 1
    rest = tail
  }
  if (length(s) > 21 && substr(s, 21, 1) == " " && substr(s, 1, 20) !~ / / &&
      is_description(substr(s, 22))) {
    tag[n] = substr(s, 1, 20)
    desc[n] = substr(s, 22)
    return 1
  }
  return 0
}
# A usage line ("ironfit fit [flags] SAMPLES.csv") with the command in bold.
function synopsis(s) {
  if (match(s, /^ironfit [a-z]+/)) {
    return "\\fB" esc(substr(s, 1, RLENGTH)) "\\fR" fmt(substr(s, RLENGTH + 1))
  }
  return fmt(s)
}
NR == 1 {
  title = $0
  sub(/^ironfit [^ ]* - /, "", title)
  version = $2
  next
}
/^usage:$/ { part = "usage"; next }
/^[a-z]+ flags:$/ { part = "flags"; command = $1; commands[++ncommands] = command; next }
/^$/ { if (part == "flags") part = ""; next }
part == "usage" && /^  ironfit / {
  line = substr($0, 3)
  if (length(line) > 34 && substr(line, 33, 2) == "  ") {
    usage[++nusage] = substr(line, 1, 32)
    sub(/ +$/, "", usage[nusage])
    purpose[nusage] = substr(line, 35)
  } else {
    usage[++nusage] = line
    purpose[nusage] = ""
  }
  next
}
part == "usage" && substr($0, 1, 36) ~ /^ +$/ && length($0) > 36 {
  purpose[nusage] = substr($0, 37)
  next
}
part == "flags" {
  i = ++nlines[command]
  raw[command, i] = $0
  next
}
# The paragraphs after the flags: "exit status: ...", "Diagnostics: ...".
/^[A-Za-z][a-z ]*: / {
  label = substr($0, 1, index($0, ":") - 1)
  sections[++nsections] = toupper(label)
  text[nsections] = substr($0, length(label) + 3)
  next
}
nsections > 0 { text[nsections] = text[nsections] " " $0; next }
{ print "make_manpage: unexpected line in ironfit help: " $0 > "/dev/stderr"; bad = 1 }
END {
  if (bad || nusage < 2 || ncommands < 2) {
    print "make_manpage: ironfit help is not in the expected layout" > "/dev/stderr"
    exit 1
  }
  print ".\\\" Generated from `ironfit help` by packaging/make_manpage.sh: do not edit."
  printf ".TH IRONFIT 1 \"%s\" \"ironfit %s\" \"User Commands\"\n", date, version
  # Flags and paths read better neither hyphenated nor stretched to the right margin.
  print ".nh"
  print ".ad l"
  print ".SH NAME"
  print "ironfit \\- " esc(title)
  print ".SH SYNOPSIS"
  for (u = 1; u <= nusage; u++) {
    if (u > 1) print ".br"
    print synopsis(usage[u])
  }
  print ".SH DESCRIPTION"
  print ".B ironfit"
  print "\\- " esc(title) "."
  print "Each command and its flags follow, as \\fBironfit help\\fR prints them."
  print ".SH COMMANDS"
  for (u = 1; u <= nusage; u++) {
    print ".TP"
    print synopsis(usage[u])
    if (purpose[u] != "") print fmt(purpose[u])
  }
  print ".SH FLAGS"
  for (c = 1; c <= ncommands; c++) {
    command = commands[c]
    printf ".SS \"%s\"\n", command
    n = 0
    for (i = 1; i <= nlines[command]; i++) {
      line = raw[command, i]
      if (line ~ /^  --/ && split_flag(substr(line, 3), ++n)) {
        # A description goes on over the lines indented deeper than the flags.
        while (i < nlines[command] && raw[command, i + 1] ~ /^   +[^ -]/) {
          continuation = raw[command, ++i]
          sub(/^ +/, "", continuation)
          desc[n] = desc[n] " " continuation
        }
        sub(/ +$/, "", tag[n])
        print ".TP"
        print fmt(tag[n])
        print fmt(desc[n])
        in_list = 1
        continue
      }
      if (in_list) { print ".PP"; in_list = 0 } else if (i > 1) print ".br"
      sub(/^  /, "", line)
      print fmt(line)
    }
    in_list = 0
  }
  for (s = 1; s <= nsections; s++) {
    printf ".SH \"%s\"\n", sections[s]
    print fmt(text[s])
  }
  print ".SH ENVIRONMENT"
  print ".TP"
  print ".B IRONFIT_MAGNETIC_DIR"
  print "a directory of the magnetic model (\\fIwmm2025.wmm\\fR, \\fIwmm2025.wmm.cof\\fR) to use"
  print "instead of the bundled one."
  print ".SH FILES"
  print ".TP"
  print ".I /usr/share/ironfit/magnetic/"
  print "the bundled World Magnetic Model (WMM2025): \\fIshare/ironfit/magnetic/\\fR of the"
  print "installation, found from the program'\''s own directory (\\fIbin/../share\\fR)."
}
')

mkdir -p "$(dirname "$output")"
# -n: no name or time stamp in the gzip header, so the same text gives the same bytes.
printf '%s\n' "$page" | gzip -9n >"$output.tmp"
mv "$output.tmp" "$output"
