# docker compose -f docker/compose.yaml up --build
# The first start prints an admin API key once (docker compose logs veritas); or set
# VERITAS_API_KEY=name:secret[:admin] (comma-separated for several).
services:
  veritas:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    environment:
      VERITAS_WORKERS: "${VERITAS_WORKERS:-2}"
      VERITAS_API_KEY: "${VERITAS_API_KEY:-}"
    volumes:
      - veritas-data:/var/lib/veritas
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  veritas-data:
