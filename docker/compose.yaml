# Two pageturn instances behind nginx:  docker compose -f docker/compose.yaml up
#
# One cache volume for all: the one-shot `precompute` service fills it with the
# demo books' tables (scripts/precompute-demo) before the servers start; the
# servers then compute any other page's tables on demand into the same volume
# (--precompute-workers), each table once for both: a server that finds another
# computing a key waits for its file (server/on_demand.hpp).
#
# A whole collection's tables are precomputed the same way on a bigger machine,
# one `pageturn precompute --cache-dir /cache ...` per page size and paper of its
# books (each uses every core), and the volume copied to the servers' hosts.
services:
  precompute:
    build: { context: .., dockerfile: docker/Dockerfile }
    command: [ "scripts/precompute-demo", "/cache" ]
    environment: [ "PAGETURN_BIN=build/release/pageturn" ]
    volumes: [ "cache:/cache" ]
  pageturn-1:
    build: { context: .., dockerfile: docker/Dockerfile }
    volumes: [ "cache:/cache" ]
    depends_on: { precompute: { condition: service_completed_successfully } }
  pageturn-2:
    build: { context: .., dockerfile: docker/Dockerfile }
    volumes: [ "cache:/cache" ]
    depends_on: { precompute: { condition: service_completed_successfully } }
  nginx:
    image: nginx:1.22
    volumes: [ "./nginx.conf:/etc/nginx/nginx.conf:ro" ]
    ports: [ "8080:8080" ]
    depends_on: [ pageturn-1, pageturn-2 ]
volumes:
  cache: {}
