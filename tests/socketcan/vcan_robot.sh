#!/bin/sh
# The whole robot, simulated, across a real kernel CAN stack: `flexctl virtual-robot --lockstep`
# (plant + 7 joint boards) against `flexctl node` on vcan0 (mtu 72, CAN FD), for DURATION seconds
# of robot time, while `candump -L` records the bus to a tmpfs. Then check_vcan_run.py checks the
# trace and both JSON summaries: the pose held, the expected frames in every cycle, none rejected;
# check_trace_tools.py the trace tools (record, decode, replay, canplayer, also on a log of
# `flexctl sim`, written first). Before the session, check_boards.py checks board management
# (flexctl boards and params, a save kept across a restart of the robot) on the same interface.
#
#   FLEX_JOINT_HOLD=JOINT_HOLD vcan_robot.sh FLEXCTL OUTDIR [DURATION_S] [CONFIG]
#
# check_user_law.py runs a user's own law through the robot API (JOINT_HOLD: examples/joint_hold's
# binary) against the virtual robot, first.
#
# Where this machine's kernel offers vcan (root, module vcan), it runs here directly; otherwise it
# boots User-Mode Linux (Debian user-mode-linux; modules can, can-raw, can-dev, vcan from
# /usr/lib/uml/modules) with the host filesystem as its root and runs itself inside as init. A
# kernel in user space is not real time: this asserts function, not timing.
set -eu

if [ "${FLEX_VCAN_GUEST:-}" = 1 ]; then
  # --- inside the UML guest (PID 1) or directly on a vcan-capable host ---
  export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
  OUT="$FLEX_OUT"
  if [ "$$" = 1 ]; then
    mount -t proc proc /proc
    mount -t sysfs sys /sys
    KV=$(uname -r)
    M=/usr/lib/uml/modules/$KV/kernel
    for mod in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
      insmod "$M/$mod"
    done
    IFACE=vcan0
    SHM="$OUT/guest-tmpfs"
    mkdir -p "$SHM"
    mount -t tmpfs tmpfs "$SHM"
  else
    IFACE=${FLEX_IFACE:-flexvcan0}
    SHM=$(mktemp -d /dev/shm/flexvcan.XXXXXX)
  fi
  run() {
    ip link add dev "$IFACE" type vcan 2>/dev/null || true
    ip link set "$IFACE" mtu 72
    ip link set up "$IFACE"
    sysctl -qw net.core.rmem_max=268435456 2>/dev/null || true
    BOARDS_RC=0
    /usr/bin/python3 "$FLEX_BOARDS_CHECK" --flexctl "$FLEX_CTL" --iface "$IFACE" --work "$SHM" --out "$OUT/boards.json" \
      > "$OUT/boards.txt" 2>&1 || BOARDS_RC=1
    # A user's own law through the robot API (examples/joint_hold) against the virtual robot.
    LAW_RC=0
    /usr/bin/python3 "$FLEX_LAW_CHECK" --flexctl "$FLEX_CTL" --joint-hold "$FLEX_JOINT_HOLD" --iface "$IFACE" \
      --out "$OUT/user_law.json" > "$OUT/user_law.txt" 2>&1 || LAW_RC=1
    # A large receive buffer: candump must not drop frames when the guest is busy.
    candump -L -r 134217728 "$IFACE" > "$SHM/trace.log" &
    DUMP=$!
    "$FLEX_CTL" record --iface "$IFACE" --out "$SHM/recorded.log" > "$SHM/record.json" 2> "$SHM/record.err" &
    RECORD=$!
    sleep 0.3
    CFG=""
    [ -n "${FLEX_CONFIG:-}" ] && CFG="--config $FLEX_CONFIG"
    # The robot runs a little longer than the node, so the node's session end (disable) ends it.
    "$FLEX_CTL" virtual-robot --iface "$IFACE" --lockstep --linger 2 --duration "$(awk "BEGIN{print $FLEX_DURATION + 1}")" $CFG \
      > "$SHM/robot.json" 2> "$SHM/robot.err" &
    ROBOT=$!
    sleep 0.5
    # The scope of joint 2: armed for the enable, captured while the robot holds its pose, uploaded
    # once the node's session has ended (the robot lingers on the wall clock for it).
    "$FLEX_CTL" scope --iface "$IFACE" --joint 2 --ticks 256 --trigger enable --out "$SHM/scope.json" --timeout 120 \
      > "$SHM/scope_run.json" 2> "$SHM/scope.err" &
    SCOPE=$!
    sleep 0.3
    # The node reads a copy of the config: once it runs, the copy is broken (a negative torque
    # rate limit) and the node gets SIGHUP; it must refuse the reload and keep its parameters
    # (the replays of the trace into the node's code check that bit for bit), then the copy is
    # restored.
    NODE_CFG_DIR="$SHM/node-config"
    SRC_CFG="${FLEX_CONFIG:-$(dirname "$FLEX_CHECK")/../../config/robots/lwr7/robot.yaml}"
    mkdir -p "$NODE_CFG_DIR"
    cp -r "$(dirname "$SRC_CFG")/." "$NODE_CFG_DIR/"
    NODE_CFG="$NODE_CFG_DIR/$(basename "$SRC_CFG")"
    # The node's wall-clock duration: the robot's time plus the start-up cycles.
    "$FLEX_CTL" node --iface "$IFACE" --lockstep --duration "$(awk "BEGIN{print $FLEX_DURATION + 0.05}")" --config "$NODE_CFG" \
      > "$SHM/node.json" 2> "$SHM/node.err" &
    NODE=$!
    for _ in $(seq 600); do  # running: some 250 cycles of frames on the bus
      [ "$(wc -l < "$SHM/trace.log")" -gt 2000 ] && break
      sleep 0.1
    done
    cp "$NODE_CFG" "$NODE_CFG.good"
    sed -i 's/^\(  torque_rate_limit_Nm_per_s:\).*/\1 -5/' "$NODE_CFG"
    kill -HUP $NODE 2>/dev/null || echo "node ended before the reload" >> "$SHM/reload.err"
    sleep 2
    cp "$NODE_CFG.good" "$NODE_CFG"
    wait $NODE || echo "node exit $?" >> "$SHM/node.err"
    wait $ROBOT || echo "robot exit $?" >> "$SHM/robot.err"
    wait $SCOPE || echo "scope exit $?" >> "$SHM/scope.err"
    # candump may lag behind on a slow guest (its socket buffer is large): wait until the trace
    # stops growing, then end it with SIGINT (it flushes and exits cleanly).
    last=-1
    for _ in $(seq 60); do
      size=$(stat -c %s "$SHM/trace.log")
      [ "$size" = "$last" ] && break
      last=$size
      sleep 0.5
    done
    kill -INT $DUMP $RECORD 2>/dev/null || true
    wait $DUMP 2>/dev/null || true
    wait $RECORD 2>/dev/null || true
    cp "$SHM/reload.err" "$OUT/" 2>/dev/null || true
    cp "$SHM/node.json" "$SHM/node.err" "$SHM/robot.json" "$SHM/robot.err" "$SHM/scope_run.json" "$SHM/scope.err" "$OUT/"
    cp "$SHM/scope.json" "$OUT/" 2>/dev/null || true
    gzip -c "$SHM/trace.log" > "$OUT/trace.log.gz"
    /usr/bin/python3 "$FLEX_CHECK" --trace "$SHM/trace.log" --node "$OUT/node.json" --robot "$OUT/robot.json" \
      --duration "$FLEX_DURATION" --flexctl "$FLEX_CTL" --scope "$SHM/scope_run.json" --scope-capture "$SHM/scope.json" \
      --out "$OUT/result.json" > "$OUT/check.txt" 2>&1
    rc=$?
    # The trace tools against the same kernel: record vs candump, python-can, canplayer, replay.
    /usr/bin/python3 "$FLEX_TRACE_CHECK" --flexctl "$FLEX_CTL" --iface "$IFACE" --recorded "$SHM/recorded.log" \
      --candump "$SHM/trace.log" --sim-log "$FLEX_SIM_LOG" --work "$SHM" --out "$OUT/trace_tools.json" \
      > "$OUT/trace_tools.txt" 2>&1 || rc=1
    cat "$OUT/trace_tools.txt" >> "$OUT/check.txt"
    cat "$OUT/boards.txt" >> "$OUT/check.txt"
    cat "$OUT/user_law.txt" >> "$OUT/check.txt"
    [ "$BOARDS_RC" = 0 ] || rc=1
    [ "$LAW_RC" = 0 ] || rc=1
    echo $rc > "$OUT/check.rc"
  }
  run || echo 99 > "$OUT/check.rc"
  if [ "$$" = 1 ]; then
    umount "$SHM" 2>/dev/null || true
    sync
    poweroff -f
  fi
  rm -rf "$SHM"
  ip link del "$IFACE" 2>/dev/null || true
  exit 0
fi

# --- on the host ---
FLEXCTL=$(readlink -f "$1")
OUT=$(mkdir -p "$2" && readlink -f "$2")
DURATION=${3:-10}
CONFIG=${4:-}
JOINT_HOLD=$(readlink -f "${FLEX_JOINT_HOLD:?set FLEX_JOINT_HOLD to examples/joint_hold\'s binary}")
[ -n "$CONFIG" ] && CONFIG=$(readlink -f "$CONFIG")
HERE=$(dirname "$(readlink -f "$0")")
SELF="$HERE/vcan_robot.sh"
rm -f "$OUT/check.rc" "$OUT/check.txt" "$OUT/result.json" "$OUT/trace_tools.json" "$OUT/boards.json" "$OUT/user_law.json"
# A CAN log of the simulator for canplayer (check_trace_tools.py: replayed at its speed), written
# here: the simulation needs no kernel CAN.
rm -rf "$OUT/sim-log"
"$FLEXCTL" sim --scenario joint-silent --out "$OUT/sim-log" --no-plots > "$OUT/sim-log.txt" 2>&1 ||
  { echo "vcan_robot: flexctl sim --scenario joint-silent failed:"; tail -20 "$OUT/sim-log.txt"; exit 1; }
SIM_LOG=$(find "$OUT/sim-log" -name '*.log' | sort | head -n 1)
[ -n "$SIM_LOG" ] || { echo "vcan_robot: flexctl sim wrote no CAN log under $OUT/sim-log"; exit 1; }
export FLEX_OUT="$OUT" FLEX_CTL="$FLEXCTL" FLEX_DURATION="$DURATION" FLEX_CONFIG="$CONFIG" FLEX_CHECK="$HERE/check_vcan_run.py" \
  FLEX_TRACE_CHECK="$HERE/check_trace_tools.py" FLEX_SIM_LOG="$SIM_LOG" FLEX_BOARDS_CHECK="$HERE/check_boards.py" \
  FLEX_LAW_CHECK="$HERE/check_user_law.py" FLEX_JOINT_HOLD="$JOINT_HOLD"

if [ "$(id -u)" = 0 ] && ip link add dev flexvcanprobe type vcan 2>/dev/null; then
  ip link del flexvcanprobe
  echo "vcan_robot: vcan on this kernel: running directly"
  FLEX_VCAN_GUEST=1 FLEX_IFACE=flexvcan0 sh "$SELF"
else
  command -v linux >/dev/null || { echo "vcan_robot: no vcan here and no User-Mode Linux (Debian user-mode-linux)"; exit 1; }
  echo "vcan_robot: booting User-Mode Linux"
  # Unknown key=value kernel parameters reach init as its environment.
  # A guard against a hung guest, not a figure: a loaded 2-core machine took 150 s for the session
  # and the trace tools (idle: ~100 s); ctest's own limit is 600 s.
  timeout $((300 + 3 * ${DURATION%.*})) linux mem=1536M root=/dev/root rootfstype=hostfs rootflags=/ rw \
    init="$SELF" FLEX_VCAN_GUEST=1 FLEX_OUT="$OUT" FLEX_CTL="$FLEXCTL" FLEX_DURATION="$DURATION" \
    FLEX_CONFIG="$CONFIG" FLEX_CHECK="$HERE/check_vcan_run.py" FLEX_TRACE_CHECK="$HERE/check_trace_tools.py" \
    FLEX_SIM_LOG="$SIM_LOG" FLEX_BOARDS_CHECK="$HERE/check_boards.py" FLEX_LAW_CHECK="$HERE/check_user_law.py" \
    FLEX_JOINT_HOLD="$JOINT_HOLD" con0=fd:0,fd:1 con=null \
    < /dev/null > "$OUT/uml-console.log" 2>&1 || true
fi

if [ ! -f "$OUT/check.rc" ]; then
  echo "vcan_robot: the run did not complete; console:"
  tail -40 "$OUT/uml-console.log" 2>/dev/null || true
  exit 1
fi
cat "$OUT/check.txt"
# A check that checked nothing must not pass: every checker must have written its report and its
# count line (tests/support/checks.py) with something checked and nothing failed.
for report in result.json trace_tools.json boards.json user_law.json; do
  [ -s "$OUT/$report" ] || { echo "vcan_robot: no $report: a checker produced no result"; exit 1; }
done
counted=$(grep -cE '^[1-9][0-9]* passed, 0 failed$' "$OUT/check.txt" || true)
if [ "$counted" != 4 ]; then
  echo "vcan_robot: $counted of the 4 checkers reported 'N passed, 0 failed' with N > 0"
  exit 1
fi
exit "$(cat "$OUT/check.rc")"
