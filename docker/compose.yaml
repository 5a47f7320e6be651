# docker compose -f docker/compose.yaml up --build
services:
  bluedart:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: bluedart:latest
    ports:
      - "8080:8080"
    environment:
      BLUEDART_WORKERS: "0"            # 0 = one per CPU given to the container
      BLUEDART_QUEUE_CAPACITY: "64"
      BLUEDART_MAX_BODY: "64M"
      BLUEDART_MAX_SAMPLES: "1000000"
      BLUEDART_MAX_FACES: "4000000"
      BLUEDART_JOB_TIMEOUT: "5m"
      BLUEDART_RESULT_TTL: "15m"
      BLUEDART_RESULT_MEMORY: "1G"
      BLUEDART_DRAIN_GRACE: "10s"
    # Longer than the longest job plus the drain grace, so SIGTERM drains instead of SIGKILL.
    stop_grace_period: 6m
    read_only: true
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    deploy:
      resources:
        limits:
          cpus: "4"
          memory: 4G
    restart: unless-stopped
