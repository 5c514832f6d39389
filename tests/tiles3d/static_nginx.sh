# Sourced by the tests that host a static export with docs/nginx-static.conf as it is (its root,
# name and port replaced): start_static_nginx DIR WORK starts nginx on a free loopback port,
# sets static_url (http://127.0.0.1:PORT) and static_nginx_pid, and fails naming what went
# wrong. The caller kills static_nginx_pid. Needs nginx and python3.
start_static_nginx() {
  local site=$1 work=$2 root port conf
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  conf=$work/patchwork-static.conf
  mkdir -p "$work"
  cp "$root/docs/nginx-static.conf" "$conf"
  local old new
  for pair in "listen 80;|listen 127.0.0.1:$port;" "root /srv/patchwork/world;|root $site;" "server_name tiles.example.org;|server_name localhost;"; do
    old=${pair%%|*} new=${pair#*|}
    grep -qF "$old" "$conf" || { echo "docs/nginx-static.conf no longer holds '$old'"; return 1; }
    python3 - "$conf" "$old" "$new" <<'PY'
import sys
path, old, new = sys.argv[1:]
with open(path) as f: text = f.read()
with open(path, 'w') as f: f.write(text.replace(old, new))
PY
  done
  # shellcheck source=tests/support/nginx.sh
  source "$root/tests/support/nginx.sh"
  nginx_config "$work" "$conf"
  nginx_start "$work" || return 1
  static_nginx_pid=$nginx_pid
  static_url=http://127.0.0.1:$port
  for _ in $(seq 100); do curl -s -o /dev/null "$static_url/tileset.json" && return 0; sleep 0.1; done
  echo "nginx did not answer on $static_url: $(tail -5 "$work/error.log")"
  return 1
}
