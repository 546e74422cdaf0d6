# spdlog from Debian's libspdlog-dev (the compiled library, with Debian's libfmt).
find_package(spdlog REQUIRED)
