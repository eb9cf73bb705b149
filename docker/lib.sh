# shellcheck shell=bash disable=SC2034  # sourced: its arrays are used by the scripts that source it
# docker/lib.sh: what docker/build.sh and docker/compose-check.sh share; sourced, not run.

# podman as these machines run it, as root: the runc runtime (crun fails on hybrid cgroups) and the
# cgroupfs manager; containers with explicit ulimits (the defaults need a capability these machines
# lack).
podman=(podman --runtime runc --cgroup-manager cgroupfs)
limits=(--ulimit nofile=1024:1024 --ulimit nproc=4096:4096)

# free_ports COUNT: COUNT free TCP ports on 127.0.0.1, on one line.
free_ports() {
  /usr/bin/python3 -c '
import socket, sys
held = [socket.socket() for _ in range(int(sys.argv[1]))]
for s in held: s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in held])' "$1"
}

# http_get PORT PATH: the whole answer to a GET of PATH on 127.0.0.1:PORT, waited for at most 2 s.
http_get() {
  exec 3<>"/dev/tcp/127.0.0.1/$1" && printf 'GET %s HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n' "$2" >&3 &&
    timeout 2 cat <&3
  exec 3<&-
}
