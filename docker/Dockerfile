# The strider image. Its build steps live in docker/build-image.sh, which CI also runs.
FROM debian:12
WORKDIR /src/strider
COPY . .
RUN bash docker/build-image.sh / && rm -rf /src/strider/build-image
CMD ["strider", "fk", "--random", "1"]
