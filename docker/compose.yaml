# Three striderd replicas behind nginx. With the images built from the repository's root (bash
# docker/build.sh builds both with podman; or
#   docker build -f docker/Dockerfile -t localhost/strider:latest .
#   docker build -f docker/nginx.Dockerfile -t localhost/strider-nginx:latest docker):
#   docker compose -f docker/compose.yaml up -d        (or podman-compose -p strider -f ...)
# nginx, on the host's port 7601 (STRIDER_HTTP_PORT), serves the viewer at /, /livez, /readyz and
# WebSocket at /ws, each connection on one of the replicas (docker/nginx.conf, the file the replicas'
# test runs, with compose/replicas.conf: it follows the service's addresses as replicas restart).
# nginx does not proxy the TCP protocol: a game server on the compose network connects to
# striderd:7600, which its DNS spreads over the replicas. The replicas share ../models, read-only,
# each loading it at start; a humanoid uploaded with humanoid.load lives on the one replica that took
# it (README, "Replicas and Kubernetes"). STRIDER_TOKEN, where set, guards humanoid.load and
# humanoid.unload on all of them.
name: strider

services:
  striderd:
    image: localhost/strider:latest
    pull_policy: never
    deploy:
      replicas: 3
    read_only: true
    restart: unless-stopped
    volumes:
      - ../models:/models:ro
    environment: [STRIDER_TOKEN]
    expose: ["7600", "7601"]
    # Ready, not only live: nginx waits for it, and a draining replica no longer counts as healthy.
    healthcheck:
      # A string: a command for the container's shell.
      test: >-
        bash -c 'exec 3<>/dev/tcp/127.0.0.1/7601
        && printf "GET /readyz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n" >&3
        && head -n 1 <&3 | grep -q " 200 "'
      interval: 5s
      timeout: 3s
      retries: 3
      start_period: 5s
    # Past striderd's 4 s drain, in which its streams' clients are told to go (and resume elsewhere).
    stop_grace_period: 10s

  nginx:
    image: localhost/strider-nginx:latest
    pull_policy: never
    build:
      context: .
      dockerfile: nginx.Dockerfile
    restart: unless-stopped
    depends_on:
      striderd: {condition: service_healthy}
    ports: ["${STRIDER_HTTP_PORT:-7601}:7601"]
    volumes:
      - ./nginx.conf:/etc/strider-nginx/nginx.conf:ro
      - ./compose/replicas.conf:/etc/strider-nginx/replicas.conf:ro
      - ./compose/listen.conf:/etc/strider-nginx/listen.conf:ro
    healthcheck:
      test: >-
        bash -c 'exec 3<>/dev/tcp/127.0.0.1/7601
        && printf "GET /livez HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n" >&3
        && head -n 1 <&3 | grep -q " 200 "'
      interval: 10s
      timeout: 3s
      retries: 3
