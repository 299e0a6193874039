#!/usr/bin/env bash
# The hybrid test rig on one machine: each robot's radio daemon in its own
# network namespace, joined by a veth pair to an "air" namespace where
# mint-air carries frames between them according to the robots' tracked
# positions. Real kernel packets, real sockets.
#
#   rig.sh up   DIR BIN ROBOTS RANGE_IN [LOSS] [OFFSETS]
#       ROBOTS: comma-separated robot ids (r0,r1,r2); OFFSETS: robot=seconds
#       pairs (r2=5.0) added to that daemon's clock. Radio daemons serve
#       ipc://DIR/radiod-ROBOT; mint-air reads DIR/out/mint.jsonl and writes
#       DIR/air-stats.json on exit. Namespace names and pids go to DIR/rig.env.
#   rig.sh down DIR
#       stops the daemons (SIGTERM) and removes the namespaces.
#   rig.sh can-run
#       exit 0 when network namespaces can be made here (root, iproute2).
set -euo pipefail
cmd=${1:?usage: rig.sh up|down|can-run ...}

case "$cmd" in
  can-run)
    command -v ip > /dev/null || { echo "no 'ip' command (iproute2)"; exit 1; }
    probe="mint-probe-$$"
    ip netns add "$probe" 2> /dev/null || { echo "cannot create network namespaces here (needs root)"; exit 1; }
    ip netns del "$probe"
    ;;
  up)
    dir=${2:?dir}; bin=${3:?bin}; robots=${4:?robots}; range=${5:?range}; loss=${6:-0}; offsets=${7:-}
    tag="m$$"  # short: interface names are limited to 15 characters
    air="mint-$tag-air"
    ip netns add "$air"
    ip netns exec "$air" ip link set lo up
    links=()
    {
      echo "air=$air"
      echo "robots=\"${robots//,/ }\""
    } > "$dir/rig.env"
    i=0
    for r in ${robots//,/ }; do
      ns="mint-$tag-$r"
      ip netns add "$ns"
      ip link add "rad-$tag-$i" type veth peer name "air-$tag-$i"
      ip link set "rad-$tag-$i" netns "$ns"
      ip link set "air-$tag-$i" netns "$air"
      ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 || true
      ip netns exec "$ns" ip link set "rad-$tag-$i" name radio0
      ip netns exec "$ns" ip addr add "10.77.0.$((i + 1))/24" broadcast 10.77.0.255 dev radio0
      ip netns exec "$ns" ip link set radio0 up
      ip netns exec "$ns" ip link set lo up
      ip netns exec "$air" ip link set "air-$tag-$i" up
      links+=(--link "$r=air-$tag-$i")
      echo "ns_$r=$ns" >> "$dir/rig.env"
      i=$((i + 1))
    done
    mkdir -p "$dir/out"
    ip netns exec "$air" "$bin/mint-air" "${links[@]}" --positions "$dir/out/mint.jsonl" --range-in "$range" \
      --loss "$loss" --stats "$dir/air-stats.json" > "$dir/air.log" 2>&1 &
    echo "pid_air=$!" >> "$dir/rig.env"
    for r in ${robots//,/ }; do
      offset=0
      for o in $offsets; do [ "${o%%=*}" = "$r" ] && offset=${o#*=}; done
      ns_var="ns_$r"
      ns=$(grep "^$ns_var=" "$dir/rig.env" | cut -d= -f2)
      # RIG_CURVE_DIR: each daemon serves with CURVE (keys DIR/radiod-ROBOT/)
      # and only the client key DIR/client/client.public, as in a lab.
      curve=()
      [ -z "${RIG_CURVE_DIR:-}" ] || curve=(--curve-keys "$RIG_CURVE_DIR/radiod-$r"
                                            --allow-client-key "$RIG_CURVE_DIR/client/client.public")
      ip netns exec "$ns" "$bin/mint-radiod" --interface radio0 --bind "ipc://$dir/radiod-$r" \
        --ack-timeout-ms 20 --clock-offset-s "$offset" "${curve[@]}" > "$dir/radiod-$r.log" 2>&1 &
      echo "pid_$r=$!" >> "$dir/rig.env"
    done
    # Up when every daemon printed its endpoint.
    for _ in $(seq 100); do
      ready=1
      for r in ${robots//,/ }; do grep -q ipc:// "$dir/radiod-$r.log" 2> /dev/null || ready=0; done
      [ $ready = 1 ] && break
      sleep 0.1
    done
    [ $ready = 1 ] || { cat "$dir"/radiod-*.log >&2; echo "rig: radio daemons did not start" >&2; exit 1; }
    ;;
  down)
    dir=${2:?dir}
    [ -f "$dir/rig.env" ] || exit 0
    pids=$(grep '^pid_' "$dir/rig.env" | cut -d= -f2)
    for p in $pids; do kill -TERM "$p" 2> /dev/null || true; done
    for p in $pids; do for _ in $(seq 50); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done; done
    for n in $(grep -E '^(air|ns_.*)=' "$dir/rig.env" | cut -d= -f2); do ip netns del "$n" 2> /dev/null || true; done
    rm -f "$dir/rig.env"
    ;;
  *) echo "rig.sh: unknown command $cmd" >&2; exit 2 ;;
esac
