# Scale-out on Redis (docs/scale-out.md): two API nodes on ports 8080 and 8081, a worker fleet
# that scales, and Redis with append-only persistence.
#   docker compose -f docker/compose.yaml up --build --scale worker=3
# One process with the embedded store instead (no Redis):
#   docker compose -f docker/compose.yaml --profile single up --build bluedart

x-bluedart: &bluedart
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: bluedart:latest
  read_only: true
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  restart: unless-stopped

x-limits: &limits
  BLUEDART_MAX_BODY: "64M"
  BLUEDART_MAX_SAMPLES: "1000000"
  BLUEDART_MAX_FACES: "4000000"
  BLUEDART_JOB_TIMEOUT: "5m"
  BLUEDART_RESULT_TTL: "15m"
  # Slow and greedy clients (issue 12; README "Slow and greedy clients"). Behind the proxy or a
  # load balancer every request comes from its address: the per-client limit is the proxy's
  # (limit_conn in docker/nginx.conf), so here it equals the total.
  BLUEDART_HEADER_TIMEOUT: "5s"
  BLUEDART_MIN_BODY_RATE: "16k"
  BLUEDART_BODY_GRACE: "10s"
  BLUEDART_MAX_CONNECTIONS: "1024"
  BLUEDART_MAX_CONNECTIONS_PER_CLIENT: "1024"

x-redis-node: &redis-node
  <<: *limits
  BLUEDART_REDIS_URL: "redis://redis:6379"
  BLUEDART_CLAIM_AFTER: "30s"
  BLUEDART_MAX_ATTEMPTS: "3"
  BLUEDART_QUEUE_CAPACITY: "10000"   # cluster-wide; Redis's maxmemory is the real bound
  # Tenants (docs/scale-out.md): with a token file of "NAME TOKEN" lines each name owns its
  # jobs, and no tenant may hold more than this many queued or running (429 past it) while
  # the workers serve the tenants round-robin. 0: no per-tenant cap.
  BLUEDART_TENANT_MAX_ACTIVE: "200"
  # BLUEDART_AUTH_TOKEN_FILE: /run/secrets/bluedart_tokens

services:
  redis:
    image: redis:7-bookworm
    # Append-only with fsync every second: a Redis restart loses nothing, a machine crash at
    # most about a second of accepted jobs (docs/scale-out.md, durability contract). No
    # eviction: a full Redis refuses new jobs (503) instead of dropping queued ones.
    command: ["redis-server", "--appendonly", "yes", "--appendfsync", "everysec",
              "--maxmemory", "2gb", "--maxmemory-policy", "noeviction"]
    volumes:
      - redis-data:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 2s
      retries: 5
    restart: unless-stopped

  api-a: &api
    <<: *bluedart
    command: ["--role", "api"]
    ports:
      - "8080:8080"
    environment:
      <<: *redis-node
      BLUEDART_DRAIN_GRACE: "10s"
    depends_on:
      redis:
        condition: service_healthy
    stop_grace_period: 30s
    deploy:
      resources:
        limits: {cpus: "1", memory: 1G}

  api-b:
    <<: *api
    ports:
      - "8081:8080"

  worker:
    <<: *bluedart
    command: ["--role", "worker", "--workers", "1"]
    # No host port: `--scale worker=N` would collide. /healthz, /readyz and /metrics answer on
    # 8080 inside the network.
    environment:
      <<: *redis-node
    depends_on:
      redis:
        condition: service_healthy
    # A worker finishes its running job on SIGTERM: longer than the longest job.
    stop_grace_period: 6m
    deploy:
      resources:
        limits: {cpus: "1", memory: 4G}

  bluedart:
    <<: *bluedart
    profiles: [single]
    ports:
      - "8080:8080"
    environment:
      <<: *limits
      BLUEDART_WORKERS: "0"            # 0 = one per CPU given to the container
      BLUEDART_QUEUE_CAPACITY: "64"
      BLUEDART_TENANT_MAX_ACTIVE: "16"   # one tenant cannot fill the 64-job queue alone
      BLUEDART_RESULT_MEMORY: "1G"
      BLUEDART_DRAIN_GRACE: "10s"
    # Longer than the longest job plus the drain grace, so SIGTERM drains instead of SIGKILL.
    stop_grace_period: 6m
    deploy:
      resources:
        limits:
          cpus: "4"
          memory: 4G

  # Optional front proxy (docker compose -f docker/compose.yaml --profile proxy up --build):
  # Debian's nginx with docker/nginx.conf in front of api-a and api-b, its timeouts and limits
  # matching the service's. Clients use port 8000; probes go to the nodes' /healthz directly.
  proxy:
    profiles: [proxy]
    build:
      context: ..
      dockerfile: docker/nginx.Dockerfile
    image: bluedart-proxy:latest
    ports:
      - "8000:8080"
    depends_on: [api-a, api-b]
    read_only: true
    tmpfs: [/tmp]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    restart: unless-stopped

volumes:
  redis-data:
