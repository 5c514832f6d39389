# shellcheck shell=bash
# For the tests that run one of docs/' nginx configurations on loopback (to be sourced):
#   nginx_config WORK SITE_CONF   writes WORK/nginx.conf: nginx's main configuration around
#                                 SITE_CONF (the document's server blocks), with every path
#                                 nginx writes (pid, logs, temporary files) under WORK, so it
#                                 runs unprivileged and touches nothing of the machine's nginx.
#   nginx_start WORK              checks and starts it (not as a daemon); sets nginx_pid.
nginx_config() {
  local work=$1 site=$2
  mkdir -p "$work"
  cat >"$work/nginx.conf" <<NGINX
user $(id -un) $(id -gn);
worker_processes 1;
pid $work/nginx.pid;
error_log $work/error.log;
events { worker_connections 256; }
http {
  access_log $work/nginx-access.log;
  client_body_temp_path $work/body;
  proxy_temp_path $work/proxy;
  fastcgi_temp_path $work/fastcgi;
  uwsgi_temp_path $work/uwsgi;
  scgi_temp_path $work/scgi;
  include $site;
}
NGINX
}

nginx_start() {
  local work=$1
  nginx -t -q -p "$work" -c "$work/nginx.conf" 2>"$work/test.log" || { echo "nginx refuses the configuration: $(cat "$work/test.log")"; return 1; }
  nginx -p "$work" -c "$work/nginx.conf" -g 'daemon off;' 2>>"$work/error.log" &
  nginx_pid=$!
}
