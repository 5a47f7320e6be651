# The front proxy of docker/compose.yaml: Debian's nginx-light with docker/nginx.conf.
FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends nginx-light \
 && rm -rf /var/lib/apt/lists/*
COPY docker/nginx.conf /etc/nginx/nginx.conf
USER www-data
EXPOSE 8080
ENTRYPOINT ["nginx", "-g", "daemon off;"]
