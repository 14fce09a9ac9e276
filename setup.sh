#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine is missing to build and test jetsph.
# Only Debian packages; nothing is downloaded at build or test time.
set -euo pipefail
packages=(build-essential cmake g++ libeigen3-dev libhdf5-dev hdf5-tools libsqlite3-dev sqlite3
          libgtest-dev libgmock-dev libbenchmark-dev libtomlplusplus-dev libcli11-dev libfmt-dev
          nlohmann-json3-dev python3 python3-matplotlib python3-h5py  # the plots: tools/report.py
          slurm-wlm slurmctld slurmd slurm-client munge bc)  # the last line: the SLURM tests (issue 10)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi
