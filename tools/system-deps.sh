#!/usr/bin/env bash
# The Debian/Ubuntu packages that `make demo` and `make test` need, listed once (.ci/run runs make test).
# Missing ones are installed when run as root with apt-get; otherwise it stops with the command to run.
# usage: tools/system-deps.sh demo|test|ros     (PY: the Python that will make the venv, default python3)
set -euo pipefail
case "${1:-}" in
  demo) pkgs=(g++ make) optional=(libosmesa6) ;;  # the demo runs without offscreen OpenGL, minus its pictures
  test) pkgs=(g++ make doctest-dev gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
              qemu-system-arm clang-format libosmesa6 chromium chromium-driver
              python3-rospy python3-rosmaster python3-sensor-msgs) optional=() ;;
  ros) pkgs=(python3-rospy python3-rosmaster python3-sensor-msgs) optional=() ;;  # the ros1:// sink and its tests
  *) echo "usage: $0 demo|test|ros" >&2; exit 2 ;;
esac
"${PY:-python3}" -c "import ensurepip, venv" 2>/dev/null || pkgs+=(python3-venv)
# the view's three.js comes from npm (make view-assets); a Node.js from elsewhere may bring its own npm
[ "$1" = ros ] || command -v npm >/dev/null || pkgs+=(npm)
if ! command -v dpkg >/dev/null; then
  echo "note: not a Debian/Ubuntu system; make sure these are installed: ${pkgs[*]} ${optional[*]}" >&2
  exit 0
fi
missing=() missing_optional=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
for p in "${optional[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing_optional+=("$p"); done
want=("${missing[@]}" "${missing_optional[@]}")
[ ${#want[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  # one line per package set; apt's and dpkg's progress go to a log, shown only when they fail
  echo "installing system packages for make $1 (about a minute): ${want[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  log=$(mktemp /tmp/telefmg-apt.XXXXXX.log)
  if ! { apt-get update -qq && apt-get install -y -qq -o Dpkg::Use-Pty=0 "${want[@]}"; } >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "apt-get failed (full log: $log)" >&2
    exit 1
  fi
  rm -f "$log"
  exit 0
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "missing system packages: ${missing[*]}; install them with:" >&2
  echo "  sudo apt-get install -y ${want[*]}" >&2
  exit 1
fi
echo "note: for the pictures install ${missing_optional[*]}: sudo apt-get install -y ${missing_optional[*]}" >&2
