#!/usr/bin/env bash
# pcc_lab setup: install every Debian package the project needs (idempotent, fast when
# already installed), then configure and build the catkin package out of tree.
#   scripts/setup.sh            -> install + build
#   PCC_SKIP_APT=1 scripts/setup.sh  -> build only
# Build folder: $PCC_BUILD_DIR, default <repo>/../<repo-name>_build (out of tree on purpose:
# an in-tree build/ confuses rosrun, see docs/ros.md).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PCC_BUILD_DIR:-$(dirname "$repo")/$(basename "$repo")_build}

pkgs=(build-essential cmake pkg-config git iproute2
      ros-core-dev rosbash python3-rospy python3-rosbag python3-roslaunch python3-rostest
      python3-rosservice python3-rostopic python3-visualization-msgs libtf2-msgs-dev python3-tf2-msgs libactionlib-dev python3-actionlib libdiagnostic-updater-dev python3-diagnostic-updater
      libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
      libeigen3-dev libhdf5-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libssl-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      python3-h5py python3-numpy python3-matplotlib python3-yaml python3-rospkg python3-std-srvs
      slurm-wlm munge valgrind)
# rviz and a virtual display (screenshots, rviz:=true): PCC_WITH_RVIZ=1 scripts/setup.sh
if [ "${PCC_WITH_RVIZ:-0}" = 1 ]; then pkgs+=(rviz xvfb imagemagick x11-utils); fi

if [ "${PCC_SKIP_APT:-0}" != 1 ]; then
  missing=()
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "[setup] installing: ${missing[*]}" >&2
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "[setup] all Debian packages present" >&2
  fi
fi

echo "[setup] building in $build" >&2
cmake -S "$repo" -B "$build" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)"
echo "$build"
