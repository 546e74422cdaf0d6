# libFuzzer targets (scripts/fuzz builds and runs them): the inputs that come
# from outside the server — a client's text messages, binary frames, cache files.
function(pageturn_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS} pageturn::warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

pageturn_add_fuzzer(fuzz_client_message LIBS pageturn::protocol)
pageturn_add_fuzzer(fuzz_frame LIBS pageturn::protocol)
pageturn_add_fuzzer(fuzz_cache_file LIBS pageturn::cache)
