#!/usr/bin/env bash
# Installs the Debian 12 packages dobshape needs, if any is missing.
#   .ci/deps.sh          install what is missing (as root: apt-get; otherwise prints the command)
#   .ci/deps.sh --check  exit 1 if something is missing, print nothing else
set -euo pipefail
PKGS=(g++ cmake make ninja-build pkgconf libeigen3-dev catch2 gnuplot-nox doxygen graphviz libjs-mathjax libcli11-dev nlohmann-json3-dev
      python3 chromium)
missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ "${1:-}" = "--check" ]; then
  [ ${#missing[@]} -eq 0 ]
  exit $?
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all Debian packages present (${PKGS[*]})"
  exit 0
fi
echo "deps: missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "deps: not root; run:  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${missing[@]}"
