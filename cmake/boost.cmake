# Boost 1.74 from Debian's libboost-dev: Beast and Asio are header-only there.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
