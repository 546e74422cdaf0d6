# Two pageturn instances behind nginx:  docker compose -f docker/compose.yaml up
services:
  pageturn-1:
    build: { context: .., dockerfile: docker/Dockerfile }
    volumes: [ "cache:/cache:ro" ]
  pageturn-2:
    build: { context: .., dockerfile: docker/Dockerfile }
    volumes: [ "cache:/cache:ro" ]
  nginx:
    image: nginx:1.22
    volumes: [ "./nginx.conf:/etc/nginx/nginx.conf:ro" ]
    ports: [ "8080:8080" ]
    depends_on: [ pageturn-1, pageturn-2 ]
volumes:
  cache: {}
