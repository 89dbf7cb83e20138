#!/usr/bin/env bash
# Installs what ILMR needs to build and test, from Debian 12's packages, and
# only what is missing (so a second run costs nothing). Run as root.
set -euo pipefail
packages=(g++ cmake ninja-build pkg-config libeigen3-dev libcli11-dev libfmt-dev
          libgtest-dev libgmock-dev libbenchmark-dev lua5.4 liblua5.4-dev
          nlohmann-json3-dev libedit-dev tmux neovim
          cyclonedds-dev cyclonedds-tools iproute2 util-linux
          valgrind libcpp-httplib-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "ilmr: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Node.js and npm for the language server's client and grammar tests and
# ilmr-mcp's MCP client tests (their packages come from the npm registry by
# `npm ci` with the committed lockfiles).
# A machine with its own Node (e.g. from NodeSource, which bundles npm) keeps it.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "ilmr: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi
