#!/usr/bin/env bash
# Installs what vkhatch needs on Debian 12, skipping what is already there:
#   Debian packages: Mesa lavapipe (CPU Vulkan) and the Vulkan loader, the Khronos
#   validation layers (tests), glslang (shader build step), Python venv support, Chromium and
#   its WebDriver (the viewer's browser tests, tests/test_viewer_browser.py);
#   then a virtual environment in .venv with vkhatch installed editable plus its test tools,
#   and lavapipe from Mesa >= 25 beside the system's (tools/install_lavapipe.sh).
# Run as root (or with sudo available). Safe to run again: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(mesa-vulkan-drivers libvulkan1 vulkan-validationlayers glslang-tools chromium chromium-driver)
command -v python3 >/dev/null 2>&1 || packages+=(python3)
python3 -c "import ensurepip, venv" >/dev/null 2>&1 || packages+=(python3-venv)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
stamp=.venv/.vkhatch-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing Python packages into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e '.[test,tools]'
  touch "$stamp"
fi
bash tools/install_lavapipe.sh
