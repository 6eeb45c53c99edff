#!/usr/bin/env bash
# Install the system libraries prednbv needs: libusb-1.0 (import open3d) and libgomp (Open3D, torch).
# As root it installs them with apt-get; otherwise it says exactly what to install and fails.
set -euo pipefail
missing=()
ldconfig -p | grep -q 'libusb-1.0.so.0' || missing+=(libusb-1.0-0)
ldconfig -p | grep -q 'libgomp.so.1' || missing+=(libgomp1)
ldconfig -p | grep -q 'libGL.so.1' || missing+=(libgl1)
ldconfig -p | grep -q 'libEGL.so.1' || missing+=(libegl1)
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  echo "system-deps: installing ${missing[*]}"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
else
  echo "system-deps: missing system libraries: ${missing[*]}. Install them, e.g. 'sudo apt-get install ${missing[*]}', then rerun make." >&2
  exit 1
fi
