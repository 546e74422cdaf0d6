# zlib from Debian's zlib1g-dev: the server's gzip of static text files.
find_package(ZLIB REQUIRED)
