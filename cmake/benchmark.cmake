# Google Benchmark from Debian's libbenchmark-dev.
find_package(benchmark REQUIRED)
