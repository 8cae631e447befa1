#!/usr/bin/env bash
# The Debian package, end to end: builds it with cpack from a built tree (into a scratch
# directory), installs it with apt-get (so its dependencies resolve), checks the installed
# program, magnetic model, man page, bash completion and systemd unit against the build's own
# ironfit, then purges it and checks that every file it installed is gone.
#   tests/deb_package_test.sh BUILD_DIR     (ctest: deb_package, label package)
# It installs into the system, as root: it runs only where CI is set or IRONFIT_PACKAGE_TEST=1,
# and otherwise exits 77 (a skip for ctest). It refuses (exit 1) to run where a package or a
# program called ironfit is installed already, rather than replace it.
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: $0 BUILD_DIR" >&2
  exit 2
fi
if [ "${IRONFIT_PACKAGE_TEST:-}" != 1 ] && { [ -z "${CI:-}" ] || [ "${CI:-}" = false ]; }; then
  echo "deb_package_test: skipped: it installs a package into the system (set IRONFIT_PACKAGE_TEST=1)"
  exit 77
fi
build=$(cd "$1" && pwd)
source_dir=$(cd "$(dirname "$0")/.." && pwd)
fail() {
  echo "deb_package_test: FAIL: $*" >&2
  exit 1
}
[ "$(id -u)" -eq 0 ] || fail "needs root (apt-get install, dpkg)"
if [ ! -x "$build/ironfit" ] || [ ! -f "$build/CPackConfig.cmake" ]; then
  fail "$build is not a built tree"
fi
status=$(dpkg-query -W -f='${db:Status-Status}' ironfit 2>/dev/null || true)
if [ -n "$status" ] && [ "$status" != not-installed ]; then
  fail "a package ironfit is on this system already ($status): not replacing it"
fi
[ ! -e /usr/bin/ironfit ] || fail "/usr/bin/ironfit exists already: not replacing it"

scratch=$(mktemp -d "${TMPDIR:-/tmp}/ironfit-deb.XXXXXX")
# apt's download user (_apt) reads the local .deb: the scratch directory must be readable.
chmod 755 "$scratch"
installed=0
model=/usr/share/ironfit/magnetic
cleanup() {
  [ ! -d "$model.hidden" ] || mv "$model.hidden" "$model"
  if [ "$installed" = 1 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get remove --purge -y -qq ironfit >/dev/null 2>&1 || true
  fi
  rm -rf "$scratch"
}
trap cleanup EXIT
start=$SECONDS
step() { echo "deb_package_test: [$((SECONDS - start)) s] $*"; }

# The version the project says (CMakeLists.txt's project()), and what the build prints.
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
[ -n "$version" ] || fail "no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt"
[ "$("$build/ironfit" --version)" = "ironfit $version" ] || fail "the build's ironfit is not $version"

step "cpack -G DEB"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/package" >"$scratch/cpack.log" 2>&1 \
  || { cat "$scratch/cpack.log"; fail "cpack"; }
debs=("$scratch"/package/ironfit_*.deb)
if [ ${#debs[@]} -ne 1 ] || [ ! -f "${debs[0]}" ]; then fail "cpack made not one ironfit_*.deb"; fi
deb=${debs[0]}
step "$(basename "$deb"), $(($(stat -c %s "$deb") / 1024)) KiB"
[ "$(dpkg-deb -f "$deb" Package)" = ironfit ] || fail "Package is not ironfit"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "Version is not $version"
[ "$(dpkg-deb -f "$deb" Section)" = science ] || fail "Section is not science"
# dpkg-shlibdeps: every library the program links is in Depends, as one of the packages that
# own a file of its name (libc6, libglog0v6, ...) or as itself (liblapack.so.3, an alternative).
depends=$(dpkg-deb -f "$deb" Depends)
mapfile -t needed < <(readelf -d "$build/ironfit" | sed -n 's/.*(NEEDED).*\[\(.*\)\]$/\1/p')
[ ${#needed[@]} -gt 0 ] || fail "readelf finds no NEEDED library in $build/ironfit"
owners=$(dpkg -S "${needed[@]/#/*/}" 2>/dev/null || true)
for library in "${needed[@]}"; do
  found=0
  [[ " $depends" == *" $library"[\ ,]* || " $depends" == *" $library" ]] && found=1
  # dpkg -S: "libc6:amd64: /lib/x86_64-linux-gnu/libc.so.6", several owners comma-separated.
  for package in $(sed -n "s|^\(.*\): /.*/$library\$|\1|p" <<<"$owners" | tr -s ', ' '\n' |
                   sed 's/:.*//'); do
    [[ " $depends," == *" $package "* || " $depends," == *" $package,"* ]] && found=1
  done
  [ "$found" = 1 ] || fail "Depends has no package of $library (dpkg-shlibdeps): $depends"
done

step "apt-get install ./$(basename "$deb")"
installed=1
(cd "$scratch/package" &&
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "./$(basename "$deb")") \
  >"$scratch/apt.log" 2>&1 || { cat "$scratch/apt.log"; fail "apt-get install"; }
mapfile -t files < <(dpkg -L ironfit)
[ ${#files[@]} -gt 5 ] || fail "dpkg -L ironfit lists ${#files[@]} paths"

step "the installed ironfit"
[ "$(/usr/bin/ironfit --version)" = "ironfit $version" ] || fail "/usr/bin/ironfit --version"
# The same fits from the installed files and from the build, in a directory of their own (no
# model beside it), the second with the local field from the installed magnetic model.
work="$scratch/work"
mkdir "$work"
samples="$source_dir/datasets/wwr-magcal/samples.csv"
compare_fit() {  # compare_fit FLAG...: both programs' exit status and --json output agree.
  local status_installed=0 status_build=0
  (cd "$work" && env -u IRONFIT_MAGNETIC_DIR /usr/bin/ironfit fit "$@" --json=- "$samples") \
    >"$work/installed.json" 2>"$work/installed.err" || status_installed=$?
  (cd "$work" && env -u IRONFIT_MAGNETIC_DIR "$build/ironfit" fit "$@" --json=- "$samples") \
    >"$work/build.json" 2>"$work/build.err" || status_build=$?
  [ "$status_installed" = "$status_build" ] ||
    fail "fit $*: exit $status_installed installed, $status_build built: $(cat "$work/installed.err")"
  case $status_installed in 0 | 4) ;; *) fail "fit $*: exit $status_installed" ;; esac
  grep -q '"offset_ut"' "$work/installed.json" || fail "fit $*: no calibration in the JSON"
  diff "$work/build.json" "$work/installed.json" >&2 || fail "fit $*: the installed program differs"
}
compare_fit --sensor=ak8963
# shellcheck disable=SC2054  # the commas are the flag's own
location=(--sensor=ak8963 --location=35.68,139.69 --date=2026-01-01)
compare_fit "${location[@]}"
grep -q '"total_ut"' "$work/installed.json" || fail "fit --location: no field model in the JSON"
# Without the installed model the same command fails: the fit above used the package's.
mv "$model" "$model.hidden"
if (cd "$work" && env -u IRONFIT_MAGNETIC_DIR /usr/bin/ironfit fit "${location[@]}" "$samples") \
  >/dev/null 2>&1; then
  fail "fit --location works without $model: it did not need the installed model"
fi
mv "$model.hidden" "$model"

step "the library's pkg-config file and the Python module"
# Found where the package put it, naming the package's directories (not the build's prefix).
flags=$(pkg-config --cflags --libs ironfit) || fail "pkg-config finds no ironfit"
[[ $flags == *-lironfit* && $flags != *local* ]] || fail "pkg-config ironfit: $flags"
for flag in $flags; do
  case $flag in -I* | -L*) [ -d "${flag:2}" ] || fail "pkg-config ironfit: no ${flag:2}" ;; esac
done
# The module is in the package whenever the build made it; it finds its own model.
if [ -e "$build/python" ] && ls "$build"/python/ironfit*.so >/dev/null 2>&1; then
  printf '%s\n' "${files[@]}" | grep -q '/python3[^/]*/dist-packages/ironfit' ||
    fail "the build made the Python module, the package does not hold it"
  module=$(cd "$work" && env -u PYTHONPATH -u IRONFIT_MAGNETIC_DIR /usr/bin/python3 -c \
    'import ironfit; print(ironfit.__file__)') || fail "/usr/bin/python3 cannot import the installed module"
  printf '%s\n' "${files[@]}" | grep -qxF "$module" || fail "python3 imports $module, not the package's"
  # The same fit as the located compare_fit above, whose build.json is the build's answer.
  located=$(cd "$work" && env -u PYTHONPATH -u IRONFIT_MAGNETIC_DIR /usr/bin/python3 -c \
    "import ironfit; print(repr(ironfit.fit('$samples', sensor='ak8963', \
location=(35.68, 139.69), date='2026-01-01').radius_ut))") ||
    fail "the installed module's fit with a location failed"
  expected=$(/usr/bin/python3 -c 'import json, sys
print(repr(json.load(open(sys.argv[1]))["imus"][0]["fit"]["radius_ut"]))' "$work/build.json") ||
    fail "no radius in the build's located fit"
  [ "$located" = "$expected" ] ||
    fail "the installed module's radius with a location is $located, the build's $expected"
fi

step "the man page"
page=$(man -w ironfit) || fail "man -w ironfit"
[ "$page" = /usr/share/man/man1/ironfit.1.gz ] || fail "man -w ironfit: $page"
zcat "$page" | grep -q '^\.TH IRONFIT 1 .*ironfit '"$version" || fail "$page: no .TH of $version"
rendered=$(MANWIDTH=80 man -l "$page" 2>"$scratch/man.err") || fail "man -l $page"
[ ! -s "$scratch/man.err" ] || fail "man -l $page warns: $(cat "$scratch/man.err")"
# Every command of `ironfit help` has its flags section in the page.
commands=$("$build/ironfit" help | sed -n 's/^\([a-z]*\) flags:$/\1/p')
[ -n "$commands" ] || fail "no commands in ironfit help"
for command in $commands; do
  grep -q "^   $command\$" <<<"$rendered" || fail "the man page has no section for $command"
done

step "the bash completion"
completion=/usr/share/bash-completion/completions/ironfit
complete_line() {  # complete_line LINE: the completions of LINE, one a line, sorted.
  bash --norc --noprofile -c 'source "$1"; COMP_LINE=$2; COMP_POINT=${#2}; _ironfit
    printf "%s\n" "${COMPREPLY[@]}"' _ "$completion" "$1" | sort
}
expected=$(grep '^f' <<<"$commands" | sort)
[ -n "$expected" ] || fail "no command of ironfit help starts with f"
[ "$(complete_line "ironfit f")" = "$expected" ] || fail "ironfit f<Tab>: $(complete_line "ironfit f")"
# fit's flags that start with --sen, as `ironfit help` lists them ("--sensor=NAME ...").
expected=$("$build/ironfit" help | sed -n '/^fit flags:$/,/^$/s/^  \(--sen[a-z_]*=\).*/\1/p' | sort)
[ -n "$expected" ] || fail "no fit flag of ironfit help starts with --sen"
[ "$(complete_line "ironfit fit --sen")" = "$expected" ] ||
  fail "ironfit fit --sen<Tab>: $(complete_line "ironfit fit --sen")"
bash --norc --noprofile -c 'source "$1"; complete -p ironfit' _ "$completion" | grep -q _ironfit ||
  fail "the completion does not register for ironfit"

step "systemd-analyze verify"
unit=/lib/systemd/system/ironfit.service
[ -f "$unit" ] || fail "no $unit"
printf '%s\n' "${files[@]}" | grep -qE '^(/usr)?/lib/systemd/system/ironfit.service$' ||
  fail "dpkg -L ironfit does not list the unit"
verify=$(systemd-analyze verify "$unit" 2>&1) || fail "systemd-analyze verify: $verify"
[ -z "$verify" ] || fail "systemd-analyze verify is not clean: $verify"
# Installed, not enabled.
[ ! -e /etc/systemd/system/multi-user.target.wants/ironfit.service ] || fail "the unit is enabled"

# An administrator's enablement (what `systemctl enable` makes) must not outlive a purge.
# --root: the links only, without a running systemd (a container's or CI's machine).
systemctl --root=/ enable ironfit.service >/dev/null 2>&1 || fail "systemctl enable ironfit.service"
[ -L /etc/systemd/system/multi-user.target.wants/ironfit.service ] || fail "the unit could not be enabled"

step "apt-get remove --purge ironfit"
DEBIAN_FRONTEND=noninteractive apt-get remove --purge -y -qq ironfit >"$scratch/apt.log" 2>&1 ||
  { cat "$scratch/apt.log"; fail "apt-get remove --purge"; }
installed=0
status=$(dpkg-query -W -f='${db:Status-Status}' ironfit 2>/dev/null || true)
[ -z "$status" ] || [ "$status" = not-installed ] || fail "ironfit is still $status"
left=()
for path in "${files[@]}"; do
  # Directories other packages share (/usr, /usr/bin) stay; the package's own go.
  if [ -d "$path" ] && [ ! -L "$path" ] && [[ $path != *ironfit* ]]; then continue; fi
  if [ -e "$path" ] || [ -L "$path" ]; then left+=("$path"); fi
done
[ ${#left[@]} -eq 0 ] || fail "left after the purge: ${left[*]}"
[ ! -e /etc/systemd/system/multi-user.target.wants/ironfit.service ] &&
  [ ! -L /etc/systemd/system/multi-user.target.wants/ironfit.service ] ||
  fail "the unit's enablement is left after the purge"
step "ok: ${#files[@]} paths installed and removed"
