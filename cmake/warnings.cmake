# Warnings (and, optionally, sanitizers) as an interface target that every
# pageturn target links PRIVATE, instead of directory-wide flags.
add_library(pageturn_warnings INTERFACE)
add_library(pageturn::warnings ALIAS pageturn_warnings)
target_compile_options(pageturn_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(PAGETURN_SANITIZE)
  target_compile_options(pageturn_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(pageturn_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(PAGETURN_FUZZ)
  # Every library instrumented for coverage-guided fuzzing and checked by ASan
  # and UBSan; only the fuzz targets link libFuzzer's main (fuzz/).
  target_compile_options(pageturn_warnings INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(pageturn_warnings INTERFACE -fsanitize=address,undefined)
endif()
