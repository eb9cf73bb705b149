# The strider image. Its build steps live in docker/build-image.sh, which CI also runs.
FROM debian:12
WORKDIR /src/strider
COPY . .
RUN bash docker/build-image.sh / && rm -rf /src/strider/build-image
EXPOSE 7600 7601
CMD ["striderd", "--host", "0.0.0.0"]
