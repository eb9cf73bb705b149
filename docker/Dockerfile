# The strider image: striderd, strider and strider-load with the web viewer, on Debian 12, as a
# non-root user. Built from the repository's root (docker/build.sh builds and checks it with podman):
#   podman build --format docker -f docker/Dockerfile -t localhost/strider:latest .
# A build behind a TLS proxy with its own CA passes it as the secret extra_ca (only the build stage
# reads it, for npm): --secret id=extra_ca,src=/etc/ssl/certs/ca-certificates.crt

FROM docker.io/library/debian:12 AS build
WORKDIR /src/strider
COPY scripts/install-deps.sh scripts/
RUN bash scripts/install-deps.sh \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends ccache \
    && rm -rf /var/lib/apt/lists/*
COPY . .
# ccache, when the build mounts a cache at /root/.cache/ccache (docker/build.sh does), shares the
# objects of the builds outside it (scripts/build.sh).
RUN --mount=type=secret,id=extra_ca \
    if [ -s /run/secrets/extra_ca ]; then export NODE_EXTRA_CA_CERTS=/run/secrets/extra_ca; fi \
    && bash scripts/build.sh build-image Release -DSTRIDER_BUILD_TESTS=OFF -DCMAKE_INSTALL_PREFIX=/usr/local \
    && DESTDIR=/staging cmake --install build-image \
    && rm -rf /staging/usr/local/include /staging/usr/local/lib

FROM docker.io/library/debian:12
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends libtinyxml2-9 \
    && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/* \
    && useradd --system --uid 10001 --user-group --home-dir /nonexistent --shell /usr/sbin/nologin strider \
    && mkdir /models
COPY --from=build /staging/usr/local/ /usr/local/
# Humanoid files loaded at start and named by humanoid.load's "file": mount yours here.
VOLUME /models
USER 10001:10001
EXPOSE 7600 7601
STOPSIGNAL SIGTERM
# /livez over bash's /dev/tcp: the image needs no HTTP client.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/7601 && printf 'GET /livez HTTP/1.1\\r\\nHost: localhost\\r\\nConnection: close\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
CMD ["striderd", "--host", "0.0.0.0", "--models", "/models"]
