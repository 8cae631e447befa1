#!/usr/bin/env bash
# Fails, naming the file (and the function), when the program's shape breaks the house rules:
# a source file outside tests/ over 600 lines, or a function in solver/, pipeline/ or report/
# over 80 lines (its signature's first line to its closing brace). Sources are the .cc and .h
# files git tracks (every one below the folder when it is not a git checkout).
#   tests/shape_test.sh [TOP]      check TOP (default: the checkout this script is in)
#   tests/shape_test.sh --self-test  check hand-made files that must and must not be reported
# A small brace matcher rather than a C++ parser: comments, string, character and raw string
# literals and preprocessor lines are blanked first, so that their braces do not count; only a
# brace opened at namespace or class scope after a parameter list starts a function, so that
# lambdas and blocks inside a function are part of it.
set -u
readonly kMaxFileLines=600
readonly kMaxFunctionLines=80

check() {  # check TOP: prints one line per finding, exits 1 when there is one.
  local top=$1
  local files
  if git -C "$top" rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    files=$(git -C "$top" ls-files -- '*.cc' '*.h')
  else
    files=$(cd "$top" && find . -name '*.cc' -o -name '*.h' | sed 's|^\./||' | sort)
  fi
  local program
  program=$(cat << 'EOF'
import os
import re
import sys

top, max_file_lines, max_function_lines = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
function_folders = ("solver/", "pipeline/", "report/")


def blank(text):
    """The text with comments, literals and preprocessor lines as spaces (newlines kept)."""
    out = list(text)
    i, n = 0, len(text)

    def clear(start, end):
        for k in range(start, min(end, n)):
            if out[k] != "\n":
                out[k] = " "

    at_line_start = True
    while i < n:
        c = text[i]
        if c == "\n":
            at_line_start = True
            i += 1
            continue
        if at_line_start and c == "#":  # A directive, with its continuation lines.
            j = i
            while j < n and not (text[j] == "\n" and text[j - 1] != "\\"):
                j += 1
            clear(i, j)
            i = j
            continue
        if not c.isspace():
            at_line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            clear(i, j)
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            clear(i, j)
            i = j
        elif c == '"' and re.search(r"(?<![\w])(?:u8|u|U|L)?R$", text[max(0, i - 4):i]):
            # A raw string: R"delimiter( ... )delimiter", with no escapes inside.
            m = re.match(r'"([^()\\ ]{0,16})\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            clear(i + 1, j - 1)
            i = j
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum() and
                                             i + 1 < n and text[i + 1].isalnum())):
            # A string or character literal (a ' between two digits separates digits: 1'000).
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            clear(i + 1, j)
            i = j + 1
        else:
            i += 1
    return "".join(out)


FUNCTION_HEAD = re.compile(
    r"\)\s*(?:(?:const|noexcept|override|final|mutable|volatile|&|&&)\s*)*"
    r"(?:->[^{};]*)?(?::[^{};]*)?$", re.S)
CONTROL = re.compile(r"^(?:if|for|while|switch|catch|do|else|try)\b")


def classify(head):
    """What a brace at namespace or class scope opens, from the text before it."""
    head = re.sub(r"^(?:(?:public|private|protected)\s*:\s*)+", "", head.strip())
    if re.match(r"^(?:inline\s+)?namespace\b", head) or re.match(r'^extern\s*""\s*$', head):
        return "namespace"
    if re.search(r"\b(?:class|struct|union|enum)\b", head) and "(" not in head:
        return "class"
    if "(" in head and FUNCTION_HEAD.search(head) and not CONTROL.match(head):
        return "function"
    if re.search(r"\)\s*:", head) and not re.search(r"\)\s*$", head):
        return "initializer"  # A member's braced initializer in a constructor's list.
    return "other"


def without_attributes(head):
    """The head without __attribute__((...)), alignas(...) and [[...]], which look like calls."""
    head = re.sub(r"\[\[.*?\]\]", " ", head)
    while True:
        m = re.search(r"\b(?:__attribute__|alignas|__declspec)\s*\(", head)
        if not m:
            return head
        depth, k = 0, m.end() - 1
        while k < len(head):
            depth += {"(": 1, ")": -1}.get(head[k], 0)
            k += 1
            if depth == 0:
                break
        head = head[:m.start()] + " " + head[k:]


def name_of(head):
    head = " ".join(without_attributes(head).split())
    m = re.search(r"(operator\s*(?:\(\)|[^\s(]+))\s*\(", head)
    if m:
        return m.group(1)
    m = re.search(r"([A-Za-z_~][\w:~<>]*)\s*=\s*\[", head)  # A lambda held in a variable.
    if m:
        return m.group(1)
    depth = 0
    for k, ch in enumerate(head):
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
        elif ch == "(" and depth <= 0:
            m = re.search(r"([A-Za-z_~][\w:~]*)\s*$", head[:k])
            return m.group(1) if m else head[:k].strip()
    return head


def long_functions(text):
    """(first line, last line, name) of every function definition, 1-based."""
    code = blank(text)
    line_of = [0] * (len(code) + 1)
    line = 1
    for k, ch in enumerate(code):
        line_of[k] = line
        if ch == "\n":
            line += 1
    found = []
    scopes = []  # (kind, start offset of its head)
    head_start = 0
    for k, ch in enumerate(code):
        if ch in ";":
            if not any(kind in ("function", "other") for kind, _ in scopes):
                head_start = k + 1
        elif ch == "{":
            inside_code = any(kind in ("function", "other") for kind, _ in scopes)
            kind = "block" if inside_code else classify(code[head_start:k])
            start = head_start
            while start < k and code[start].isspace():
                start += 1
            scopes.append((kind, start))
            if kind != "initializer" and not inside_code:
                head_start = k + 1
        elif ch == "}":
            if not scopes:
                continue
            kind, start = scopes.pop()
            if kind == "function":
                found.append((line_of[start], line_of[k], name_of(code[start:code.index("{", start)])))
            if kind != "initializer" and not any(
                    s in ("function", "other") for s, _ in scopes):
                head_start = k + 1
    return found


status = 0
for path in sys.stdin.read().split():
    if path.startswith("tests/"):
        continue
    try:
        with open(os.path.join(top, path), encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        print(f"shape: {path}: cannot read: {e.strerror}")
        status = 1
        continue
    lines = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
    if lines > max_file_lines:
        print(f"shape: {path} has {lines} lines (at most {max_file_lines} outside tests/)")
        status = 1
    if path.startswith(function_folders):
        for first, last, name in long_functions(text):
            length = last - first + 1
            if length > max_function_lines:
                print(f"shape: {path}:{first} {name} is {length} lines "
                      f"(at most {max_function_lines} in solver/, pipeline/ and report/)")
                status = 1
sys.exit(status)
EOF
  )
  printf '%s\n' "$files" | python3 -c "$program" "$top" "$kMaxFileLines" "$kMaxFunctionLines"
}

# Files made here that the check must report, and files it must let pass; the check has to
# fail on the first kind, or it proves nothing about the tree.
self_test() {
  local dir
  dir=$(mktemp -d) || return 1
  mkdir -p "$dir/solver" "$dir/io" "$dir/tests" "$dir/fuzz" "$dir/report"
  body() {  # body N: N statement lines.
    local i
    for ((i = 0; i < $1; ++i)); do echo "  x += $i;"; done
  }
  {
    echo '#include "solver/a.h"'
    echo 'namespace ironfit {'
    echo 'namespace {'
    echo 'int Exactly80(int x) {'; body 77; echo '  return x;'; echo '}'  # 80 lines.
    echo 'const char* Tricky(int x) {'
    echo '  const char* a = "}}{"; char b = '"'}'"'; const char* c = R"raw(}})raw";'
    echo '  // } a brace in a comment'
    echo '  /* } and { */ auto f = [&](int y) { return y + 1; };'
    echo '  if (x > 1'"'"'000) { x = f(x); }'
    echo '  return a + b + *c;'
    echo '}'
    echo '}  // namespace'
    echo 'struct Holder {'
    echo '  int value{0};'
    echo '  Holder(int v) : value{v} {}'
    echo '  int Inline81() const {'; body 78; echo '  return value;'; echo '  }'  # 81 lines.
    echo '};'
    echo 'template <typename T>'
    echo 'T Over80(T x)'
    echo '{'; body 79; echo '  return x;'; echo '}'  # 84 lines from `template`.
    echo '}  // namespace ironfit'
  } > "$dir/solver/a.cc"
  { echo 'void Long() {'; body 200; echo '}'; } > "$dir/io/long_function.cc"  # Not checked.
  { echo '__attribute__((always_inline)) inline void Long() {'; body 99; echo '}'; } \
    > "$dir/report/b.h"
  body 601 > "$dir/io/big.cc"
  body 600 > "$dir/io/exactly_600.h"
  body 601 > "$dir/fuzz/big.cc"
  body 900 > "$dir/tests/big_test.cc"
  (cd "$dir" && git init -q && git add .) || return 1
  local out status=0
  out=$(check "$dir")
  local expected=(
    "shape: solver/a.cc:95 Inline81 is 81 lines"
    "shape: solver/a.cc:177 Over80 is 84 lines"
    "shape: report/b.h:1 Long is 101 lines"
    "shape: io/big.cc has 601 lines"
    "shape: fuzz/big.cc has 601 lines"
  )
  for line in "${expected[@]}"; do
    if ! grep -qF "$line" <<< "$out"; then
      echo "shape self-test: missed '$line'"
      status=1
    fi
  done
  local reported
  reported=$(grep -c '^shape: ' <<< "$out")
  if [ "$reported" -ne ${#expected[@]} ]; then
    echo "shape self-test: ${#expected[@]} findings expected, $reported reported:"
    echo "$out"
    status=1
  fi
  rm -rf "$dir"
  [ $status -eq 0 ] && echo "shape self-test: ok"
  return $status
}

if [ "${1:-}" = "--self-test" ]; then
  self_test
  exit $?
fi
check "${1:-$(dirname "$0")/..}"
status=$?
[ $status -eq 0 ] && echo "shape: ok"
exit $status
