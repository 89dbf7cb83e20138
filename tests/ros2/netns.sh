#!/usr/bin/env bash
# Runs a command in a private network namespace with only the loopback
# interface up, and Cyclone DDS configured for it (cyclonedds-lo.xml): the
# ROS 2 tests never touch the host's network. As root `unshare -n`; as
# another user a user namespace as well (`unshare -rn`).
#   tests/ros2/netns.sh COMMAND [ARGS...]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ "${ILMR_IN_NETNS:-}" != 1 ]; then
  if [ "$(id -u)" = 0 ]; then ns=(unshare -n); else ns=(unshare -rn); fi
  exec env ILMR_IN_NETNS=1 "${ns[@]}" "$0" "$@"
fi
ip link set lo up
export CYCLONEDDS_URI="file://$here/cyclonedds-lo.xml"
unset ROS_DOMAIN_ID
exec "$@"
