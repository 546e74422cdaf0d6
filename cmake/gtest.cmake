# GoogleTest from Debian's libgtest-dev / libgmock-dev.
find_package(GTest REQUIRED)
include(GoogleTest)
