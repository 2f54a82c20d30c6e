# A Prometheus image for the deployment check (scripts/deploy-check.sh) where no image
# registry can be reached: Debian's prometheus package on the same Debian 12 base as mapfw's
# image, started with the flags of prom/prometheus's image, so docker-compose.yml's
# prometheus service runs it unchanged (deploy/test/compose.test.yml swaps the image only).
FROM debian:12
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends prometheus \
 && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /prometheus
EXPOSE 9090
ENTRYPOINT ["/usr/bin/prometheus"]
CMD ["--config.file=/etc/prometheus/prometheus.yml", "--storage.tsdb.path=/prometheus", "--web.listen-address=0.0.0.0:9090"]
