# bluedart-server image. Build from the repository root:
#   docker build -f docker/Dockerfile -t bluedart .
# The builder stage runs docker/build-steps.sh, the same script CI runs, so the image and the
# tested build cannot drift apart.

FROM debian:bookworm AS builder
# The same dependency list as `make test` (scripts/install-deps.sh), so builds agree.
COPY scripts/install-deps.sh /src/scripts/install-deps.sh
RUN bash /src/scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN /src/docker/build-steps.sh --build-dir /build --stage /stage --jobs "$(nproc)"

FROM debian:bookworm-slim
COPY docker/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update -qq \
 && grep -v '^#' /tmp/runtime-packages.txt | xargs apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system bluedart \
 && useradd --system --gid bluedart --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin bluedart
COPY --from=builder /stage/usr/local/bin/ /usr/local/bin/
USER bluedart:bluedart
ENV BLUEDART_HOST=0.0.0.0 \
    BLUEDART_PORT=8080
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["/usr/local/bin/bluedart-server", "--healthcheck"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/bluedart-server"]
