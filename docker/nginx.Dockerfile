# nginx for docker/compose.yaml: Debian 12's nginx-light on the same debian:12 base as the strider
# image, run by nginx-start.sh with the docker/nginx.conf (and the replicas.conf and listen.conf
# beside it) that the compose file mounts at /etc/strider-nginx. Built from docker/:
#   podman build --format docker -f docker/nginx.Dockerfile -t localhost/strider-nginx:latest docker
FROM docker.io/library/debian:12
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends nginx-light \
    && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/* \
    && mkdir /etc/strider-nginx
COPY nginx-start.sh /usr/local/bin/
EXPOSE 7601
# SIGTERM: nginx stops at once and closes its connections, and the clients reconnect (a graceful
# SIGQUIT would wait for every stream to end).
STOPSIGNAL SIGTERM
CMD ["nginx-start.sh"]
