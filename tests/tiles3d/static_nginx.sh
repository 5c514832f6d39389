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
  cat > "$work/nginx.conf" <<NGINX
user $(id -un) $(id -gn);
worker_processes 1;
pid $work/nginx.pid;
error_log $work/error.log;
events { worker_connections 256; }
http {
  access_log $work/access.log;
  client_body_temp_path $work/body;
  proxy_temp_path $work/proxy;
  fastcgi_temp_path $work/fastcgi;
  uwsgi_temp_path $work/uwsgi;
  scgi_temp_path $work/scgi;
  include $conf;
}
NGINX
  nginx -t -q -p "$work" -c "$work/nginx.conf" 2>"$work/test.log" || { echo "nginx refuses docs/nginx-static.conf: $(cat "$work/test.log")"; return 1; }
  nginx -p "$work" -c "$work/nginx.conf" -g 'daemon off;' 2>>"$work/error.log" &
  static_nginx_pid=$!
  static_url=http://127.0.0.1:$port
  for _ in $(seq 100); do curl -s -o /dev/null "$static_url/tileset.json" && return 0; sleep 0.1; done
  echo "nginx did not answer on $static_url: $(tail -5 "$work/error.log")"
  return 1
}
