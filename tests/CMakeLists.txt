# One GoogleTest executable per suite; tests/<layer>/test_<concept>.cpp mirrors
# <layer>/<concept>.cpp. pageturn_add_test(NAME SOURCES... LIBS...)
function(pageturn_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main pageturn::warnings)
  # Where the sources and the built binaries are, compiled in (gtest_discover_tests
  # cannot pass an ENVIRONMENT list of two variables: it splits it at the ';').
  # The environment variables of the same names still override them.
  target_compile_definitions(${name} PRIVATE
    PAGETURN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PAGETURN_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "PAGETURN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(models)
add_subdirectory(protocol)
add_subdirectory(cache)
add_subdirectory(server)
add_subdirectory(cli)

# The golden poses (tests/golden/golden.cpp): every model's output as recorded.
add_executable(test_golden golden/golden.cpp)
target_link_libraries(test_golden PRIVATE pageturn::cache GTest::gtest pageturn::warnings)
target_compile_definitions(test_golden PRIVATE PAGETURN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_golden DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PAGETURN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
add_subdirectory(bench)
