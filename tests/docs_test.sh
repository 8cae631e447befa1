#!/usr/bin/env bash
# Fails when the documentation no longer tells the truth about the program:
#   - a marked sample output in README.md or docs/*.md differs from what the build prints now
#     (docs/regenerate.sh writes them into a copy; the diff is shown; fix: docs/regenerate.sh);
#   - the README is over 200 lines;
#   - a relative link in README.md, CHANGELOG.md or docs/*.md names a file (or a heading of a
#     Markdown file) that does not exist;
#   - the documentation cites the old out-of-tree contract file, or uses the retired words for
#     the classic min/max method and the legacy firmware formula.
#   tests/docs_test.sh BUILD_DIR     (BUILD_DIR holds the ironfit binary)
set -u
[ $# -eq 1 ] || { echo "usage: tests/docs_test.sh BUILD_DIR" >&2; exit 2; }
top="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "$1" 2> /dev/null && pwd)" || { echo "docs: no build directory $1" >&2; exit 2; }
cd "$top"
status=0
fail() {
  echo "docs: $*"
  status=1
}

# ---- samples ------------------------------------------------------------------------------------
copy="$(mktemp -d)"
trap 'rm -rf "$copy"' EXIT
mkdir -p "$copy/docs"
cp "$top/README.md" "$copy/"
cp "$top"/docs/*.md "$copy/docs/"
if ! "$top/docs/regenerate.sh" "$build" --into="$copy" --no-png; then
  fail "docs/regenerate.sh failed (above)"
fi
for file in README.md docs/*.md; do
  if ! diff -u --label "$file (in the repository)" --label "$file (what $build/ironfit prints)" \
      "$top/$file" "$copy/$file"; then
    fail "$file: a sample output differs from what the program prints (run docs/regenerate.sh $build)"
  fi
done

# ---- the README's length ----------------------------------------------------------------------
lines=$(wc -l < "$top/README.md")
[ "$lines" -le 200 ] || fail "README.md has $lines lines (at most 200; move the rest to docs/)"

documents=(README.md CHANGELOG.md docs/*.md)

# ---- wording ------------------------------------------------------------------------------------
# The patterns are spelled so that this file does not contain the words it forbids.
old_contract='interface[.]md'
if grep -nI -- "$old_contract" "${documents[@]}"; then
  fail "the documentation cites the old contract file: cite docs/cli.md or docs/calibration-format.md"
fi
# synth's flag --seed and the truth file's member "seed" are a random generator's starting
# value, not the retired name; everything else spelled so is.
if sed -E -e 's/--s[e]ed\b//g' -e 's/"s[e]ed"|`s[e]ed`//g' "${documents[@]}" |
    grep -qiE 's[e]ed|ESEMPI[O]'; then
  for document in "${documents[@]}"; do
    sed -E -e 's/--s[e]ed\b//g' -e 's/"s[e]ed"|`s[e]ed`//g' "$document" |
      grep -niE 's[e]ed|ESEMPI[O]' | sed "s|^|$document:|"
  done
  fail "retired wording above: say \"the classic min/max method\" and \"the legacy firmware formula\""
fi

# ---- links --------------------------------------------------------------------------------------
# GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
anchors_of() {
  grep -E '^#{1,6} ' "$1" | sed -E 's/^#+ +//' | tr 'A-Z' 'a-z' |
    sed -E 's/[^a-z0-9 _-]//g; s/ /-/g'
}
for document in "${documents[@]}"; do
  dir="$(dirname "$document")"
  # Inline links and images: ](target) outside code spans.
  while IFS= read -r target; do
    case "$target" in
      http://* | https://* | mailto:*) continue ;;
    esac
    path="${target%%#*}"
    anchor=""
    [ "$path" = "$target" ] || anchor="${target#*#}"
    if [ -z "$path" ]; then
      file="$document"
    else
      file="$dir/$path"
    fi
    if [ ! -e "$file" ]; then
      fail "$document: link to '$target': no such file"
    elif [ -n "$anchor" ] && [[ "$file" == *.md ]] && ! anchors_of "$file" | grep -qxF "$anchor"; then
      fail "$document: link to '$target': no heading with that anchor in $file"
    fi
  done < <(sed -E 's/`[^`]*`//g' "$document" | grep -oE '\]\([^) ]+\)' | sed -E 's/^\]\(//; s/\)$//')
done

[ $status -eq 0 ] && echo "docs: ok"
exit $status
