#!/usr/bin/env bash
# Fails when a lower layer includes a header of a higher one. Linking catches a use of a
# higher layer's symbols; this catches the include that would start it. Bottom up:
#   common <- sensors, solver <- io <- report <- pipeline <- service <- tools
# sensors and solver are siblings: neither includes the other. library/ (the public interface's
# implementation) stands on pipeline beside service, and the public header include/ironfit/
# includes none of the layers: a program built against it sees the standard library only.
set -u
top=${1:-$(dirname "$0")/..}
status=0
check() {  # check LAYER FORBIDDEN...
  local layer=$1; shift
  for forbidden in "$@"; do
    if grep -rnE "#include \"$forbidden/" "$top/$layer" --include='*.h' --include='*.cc'; then
      echo "layering: $layer/ must not include $forbidden/"
      status=1
    fi
  done
}
check common sensors solver io report pipeline service tools library
check sensors solver io report pipeline service tools library
check solver sensors io report pipeline service tools library
check io report pipeline service tools library
check report pipeline service tools library
check pipeline service tools library
check service tools library
check library service tools
check include common sensors solver io report pipeline service tools library
[ $status -eq 0 ] && echo "layering: ok"
exit $status
