#!/usr/bin/env bash
# Installs what dermis needs on a Debian 12 machine: system packages (only those missing),
# a virtual environment in .venv with the package and its test extras, and the npm reader used
# by the texture tests. Safe to run again: every step is skipped when already done.
set -euo pipefail
cd "$(dirname "$0")/.."

system_packages=(python3 python3-venv python3-pip libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri
                 glslang-tools chromium)
missing=()
for package in "${system_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
# Node.js and npm (for the independent KTX2 reader in the tests) may come from elsewhere than
# Debian; a working npm on the PATH is enough.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if ((${#missing[@]})); then
  echo "dermis setup: installing system packages: ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${missing[@]}"
fi

python=${PYTHON:-python3}
if [[ ! -x .venv/bin/python ]]; then
  "$python" -m venv .venv
fi
stamp=.venv/.dermis-installed
if [[ ! -f $stamp || pyproject.toml -nt $stamp ]]; then
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".[test]"
  touch "$stamp"
fi

if [[ -f tests/js/package.json && ! -d tests/js/node_modules ]]; then
  (cd tests/js && npm ci --silent --no-audit --no-fund)
fi
