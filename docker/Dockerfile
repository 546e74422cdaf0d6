# One pageturn instance: Debian 12, the project's own set-up and a release build.
#   docker build -f docker/Dockerfile -t pageturn .
FROM debian:12
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      build-essential cmake pkg-config ca-certificates \
      libeigen3-dev libboost-dev nlohmann-json3-dev libspdlog-dev libfmt-dev \
      libgtest-dev libgmock-dev libbenchmark-dev nodejs npm \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN npm ci --prefix web --omit=dev --no-audit --no-fund \
 && cmake --preset release -DPAGETURN_BUILD_TESTS=OFF -DPAGETURN_BUILD_BENCH=OFF \
 && cmake --build --preset release
EXPOSE 8080
# The turn cache is a volume shared by the instances: filled with the demo tables by
# compose.yaml's precompute service, and by each server with the tables it computes on
# demand.
CMD ["build/release/pageturn", "serve", "--address", "0.0.0.0", "--port", "8080", \
     "--web-root", "web", "--cache-dir", "/cache"]
