#!/usr/bin/env bash
# The PostgreSQL server of gaitlab tune's tests (tests/CMakeLists.txt: the TunePostgres fixture).
#   tests/tune_postgres.sh start DIR   a private cluster in DIR/data, on 127.0.0.1 only, on a free port
#                                      (written to DIR/port), with database gaitlab_test of user gaitlab
#   tests/tune_postgres.sh stop DIR    stops it and removes DIR
# The server refuses to run as root (the suite runs as root on CI): as root, it runs as the `postgres`
# user that Debian's postgresql package makes. Loopback only: listen_addresses is 127.0.0.1 and
# connections come through a socket in DIR. The cluster is a test's scratch: fsync is off.
set -euo pipefail
command=${1:?start or stop}
dir=${2:?the folder of the cluster}
bin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1)
if [[ -z $bin ]]; then
  echo "tune_postgres.sh: no PostgreSQL server under /usr/lib/postgresql (bash cmake/install-deps.sh)" >&2
  exit 1
fi
as_server() {
  if [[ $(id -u) == 0 ]]; then runuser -u postgres -- "$@"; else "$@"; fi
}
case $command in
  start)
    if [[ -f $dir/data/postmaster.pid ]]; then as_server "$bin/pg_ctl" -D "$dir/data" -m immediate stop || true; fi
    rm -rf "$dir"
    mkdir -p "$dir"
    if [[ $(id -u) == 0 ]]; then chown postgres: "$dir"; fi
    as_server "$bin/initdb" -D "$dir/data" -U gaitlab --auth=trust -E UTF8 --no-locale >"$dir/initdb.log"
    # A free port: bound once on 127.0.0.1 by the kernel's choice, then given to the server.
    port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    as_server "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
      -o "-c listen_addresses=127.0.0.1 -p $port -k $dir -c fsync=off -c max_connections=50" start >/dev/null
    as_server "$bin/createdb" -h 127.0.0.1 -p "$port" -U gaitlab gaitlab_test
    echo "$port" >"$dir/port.tmp"
    mv "$dir/port.tmp" "$dir/port"
    echo "PostgreSQL on 127.0.0.1:$port ($dir)"
    ;;
  stop)
    if [[ -d $dir/data ]]; then as_server "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null || true; fi
    rm -rf "$dir"
    ;;
  *)
    echo "tune_postgres.sh: expected start or stop, got '$command'" >&2
    exit 2
    ;;
esac
