#!/bin/sh
# The strider-nginx image's command: points nginx's resolver at the container network's DNS server
# (the first nameserver of /etc/resolv.conf: 127.0.0.11 under Docker, the network's gateway under
# podman), for the replicas.conf of docker/compose.yaml, then runs nginx in the foreground.
set -eu
server=$(awk '$1 == "nameserver" { print $2; exit }' /etc/resolv.conf)
case $server in *:*) server="[$server]" ;; esac
printf 'resolver %s valid=5s ipv6=off;\n' "$server" >/etc/strider-nginx/resolver.conf
exec nginx -p /var/lib/nginx/ -c /etc/strider-nginx/nginx.conf -g 'daemon off;'
