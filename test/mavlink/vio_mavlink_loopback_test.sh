#!/usr/bin/env bash
# vio_mavlink_loopback_test.sh VIO_SIM VIO_MAVLINK SCENARIO CONFIG PYTHON RECEIVER
#
# Renders 18 s of Huang et al.'s circle, runs vio_mavlink on it towards a pymavlink receiver on the
# loopback with a forced reset (0.5 s of IMU left out at 9 s of data, after the initialization at
# about 5 s), and checks the decoded ODOMETRY messages against the run's outputs (mavlink_receiver.py).
set -euo pipefail
sim=$1 mavlink=$2 scenario=$3 config=$4 python=$5 receiver=$6
work=$(mktemp -d "${TMPDIR:-/tmp}/vio_mavlink_loopback.XXXXXX")
receiver_pid=
cleanup() {
  if [ -n "$receiver_pid" ]; then kill "$receiver_pid" 2> /dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

"$sim" --scenario "$scenario" --out "$work/sequence" --duration_s 18 --td_ms 30 --logtostderr=1 \
  2> "$work/sim.log" || { tail -n 20 "$work/sim.log"; exit 1; }

"$python" "$receiver" listen "$work/port" "$work/stop" "$work/received.json" &
receiver_pid=$!
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || { echo "the receiver did not start"; exit 1; }

"$mavlink" --dataset "$work/sequence" --udp "127.0.0.1:$(cat "$work/port")" --out "$work/run" --config "$config" \
  --force_reset_at_s 9 > "$work/mavlink.out" 2> "$work/mavlink.log" || { tail -n 40 "$work/mavlink.log"; exit 1; }
cat "$work/mavlink.out"
grep -E "initialized at|estimator failed" "$work/mavlink.log" | cut -c1-200 || true
touch "$work/stop"
wait "$receiver_pid"
receiver_pid=
"$python" "$receiver" check "$work/received.json" "$work/run"
