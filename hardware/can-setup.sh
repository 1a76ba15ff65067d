#!/usr/bin/env bash
# Bring up the bench's CAN interface for the AK80-6: classical CAN, 1 Mbit/s, automatic
# restart 100 ms after bus-off, a deep TX queue. Needs root (CAP_NET_ADMIN).
#   hardware/can-setup.sh [IFACE]          (default can0)
#   hardware/can-setup.sh --vcan [IFACE]   (a virtual bus for dry runs, default vcan0)
set -euo pipefail
if [ "${1:-}" = "--vcan" ]; then
  iface="${2:-vcan0}"
  modprobe vcan 2>/dev/null || true
  ip link show "$iface" >/dev/null 2>&1 || ip link add dev "$iface" type vcan
  ip link set "$iface" up
else
  iface="${1:-can0}"
  ip link set "$iface" down 2>/dev/null || true
  ip link set "$iface" type can bitrate 1000000 restart-ms 100
  ip link set "$iface" txqueuelen 1000
  ip link set "$iface" up
fi
ip -details link show "$iface"
