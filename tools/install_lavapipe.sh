#!/usr/bin/env bash
# Installs lavapipe from Mesa >= 25 into the virtual environment, beside (not over) the
# system's Mesa:  .venv/share/vkhatch/lavapipe/{usr/...,lvp_icd.json}
#
# On Debian 12 the system's mesa-vulkan-drivers is 22.3.6; its bookworm-backports suite has
# Mesa 25. We download that one package with apt, through a private apt configuration (its
# own sources list, package lists and cache under .venv) so that neither the system's apt
# sources nor its installed drivers change, unpack it with `dpkg -x` and write an ICD manifest
# that points at the unpacked library by absolute path. vkhatch offers this manifest to the
# Vulkan loader (VK_ADD_DRIVER_FILES) before it creates an instance; the system's drivers
# stay visible (vkhatch/gpu/drivers.py).
#
# Where the system's Mesa is already >= 25, or backports cannot be reached, it says so in one
# line and vkhatch uses the system's lavapipe. Safe to run again: it does nothing once installed.
set -uo pipefail
cd "$(dirname "$0")/.."

MIN_MAJOR=25
dest=.venv/share/vkhatch/lavapipe
manifest=$dest/lvp_icd.json

major_of() { sed -E 's/^([0-9]+:)?([0-9]+).*/\2/' <<<"$1"; }

system_version=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
if [ -n "$system_version" ] && [ "$(major_of "$system_version")" -ge "$MIN_MAJOR" ]; then
  echo "lavapipe: the system's Mesa $system_version is new enough; using it"
  exit 0
fi
if [ -f "$manifest" ] && [ -f "$dest/VERSION" ]; then
  exit 0  # already installed
fi

fallback() {
  echo "lavapipe: $1; falling back to the system's lavapipe (Mesa ${system_version:-not installed})"
  rm -rf "$dest.tmp"
  exit 0
}

# shellcheck disable=SC1091
codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
[ "$codename" = "bookworm" ] || fallback "this is not Debian 12 (codename '${codename:-unknown}'), no backports suite known"
arch=$(dpkg --print-architecture)
# The mirror the system already uses for bookworm (so a local mirror keeps working).
mirror=$(apt-get indextargets --format '$(REPO_URI) $(CODENAME)' 'Created-By: Packages' 2>/dev/null |
  awk -v c="$codename" '$2 == c {print $1; exit}')
[ -n "$mirror" ] || fallback "no apt source for $codename found to take the backports suite from"

rm -rf "$dest.tmp"
mkdir -p "$dest.tmp/apt/lists/partial" "$dest.tmp/apt/cache/archives/partial"
work=$(cd "$dest.tmp" && pwd)
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
echo "deb [signed-by=$keyring] $mirror $codename-backports main" >"$work/apt/sources.list"
apt_opts=(
  -o "Dir::Etc::SourceList=$work/apt/sources.list" -o "Dir::Etc::SourceParts=/dev/null"
  -o "Dir::State::Lists=$work/apt/lists" -o "Dir::Cache=$work/apt/cache"
  -o "Dir::State::Status=/var/lib/dpkg/status" -o "Debug::NoLocking=1" -o "APT::Sandbox::User=root"
)
apt-get "${apt_opts[@]}" -qq update >/dev/null 2>&1
ls "$work"/apt/lists/*Packages* >/dev/null 2>&1 || fallback "$codename-backports could not be reached at $mirror"
version=$(apt-cache "${apt_opts[@]}" madison mesa-vulkan-drivers 2>/dev/null |
  awk -F'|' -v s="$codename-backports" '$3 ~ s && $3 ~ /Packages/ {gsub(/ /, "", $2); print $2; exit}')
[ -n "$version" ] || fallback "$codename-backports has no mesa-vulkan-drivers for $arch"
[ "$(major_of "$version")" -ge "$MIN_MAJOR" ] || fallback "$codename-backports has only Mesa $version"
(cd "$work" && apt-get "${apt_opts[@]}" -qq download "mesa-vulkan-drivers=$version" >/dev/null 2>&1) ||
  fallback "downloading mesa-vulkan-drivers $version failed"
deb=$(ls "$work"/mesa-vulkan-drivers_*.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || fallback "downloading mesa-vulkan-drivers $version left no package"
dpkg -x "$deb" "$work" || fallback "unpacking $deb failed"
library=$(find "$work/usr/lib" -name libvulkan_lvp.so | head -n1)
[ -n "$library" ] || fallback "mesa-vulkan-drivers $version has no libvulkan_lvp.so"
api=$(sed -nE 's/.*"api_version": *"([^"]+)".*/\1/p' "$work"/usr/share/vulkan/icd.d/lvp_icd*.json | head -n1)

# Keep only the lavapipe library; the package's other drivers and its apt state are not needed.
rm -rf "$dest"
mkdir -p "$dest"
final=$(cd "$dest" && pwd)
cp "$library" "$final/libvulkan_lvp.so"
cat >"$final/lvp_icd.json" <<EOF
{
    "file_format_version": "1.0.0",
    "ICD": {
        "library_path": "$final/libvulkan_lvp.so",
        "api_version": "${api:-1.3.0}"
    }
}
EOF
echo "$version" >"$final/VERSION"
rm -rf "$dest.tmp"
echo "lavapipe: installed Mesa $version into $dest (the system's Mesa ${system_version:-none} is untouched)"
